//! Validation of a parsed problem file into a typed problem.

use std::path::Path;

use nalgebra::SVector;

use crate::bounds::BoxBounds;
use crate::cost::RunningCost;
use crate::error::SpecError;
use crate::integrator::IntegratorKind;
use crate::problem::{AnyProblem, Problem};
use crate::spec::{ProblemFile, ProblemSection, SystemSpec};
use crate::system::System;
use crate::systems::Oscillator;

struct Ctx<'a> {
    file: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, key: impl Into<String>, reason: impl Into<String>) -> SpecError {
        SpecError::invalid(self.file, key, reason)
    }

    fn finite(&self, key: &str, v: f64) -> Result<f64, SpecError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be a finite number (got {v})")))
        }
    }

    fn vector<const N: usize>(&self, key: &str, v: &[f64]) -> Result<SVector<f64, N>, SpecError> {
        if v.len() != N {
            return Err(self.err(
                key,
                format!("expected {N} value(s) for this system, got {}", v.len()),
            ));
        }
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{key}[{i}]"), *x)?;
        }
        Ok(SVector::from_column_slice(v))
    }
}

/// Validate `spec` (read from `file`) into a typed problem.
pub(crate) fn validate(file: &Path, spec: &ProblemFile) -> Result<AnyProblem, SpecError> {
    let ctx = Ctx { file };
    let problem = match &spec.system {
        SystemSpec::Oscillator { omega } => {
            let omega = ctx.finite("system.omega", *omega)?;
            if omega < 0.0 {
                return Err(ctx.err("system.omega", format!("must be >= 0 (got {omega})")));
            }
            AnyProblem::Oscillator(typed(&ctx, Oscillator { omega }, spec)?)
        }
    };
    validate_planners(&ctx, spec)?;
    validate_experiments(&ctx, spec)?;
    validate_checks(&ctx, spec)?;
    Ok(problem)
}

fn typed<const NX: usize, const NU: usize, S: System<NX, NU>>(
    ctx: &Ctx,
    system: S,
    spec: &ProblemFile,
) -> Result<Problem<NX, NU, S>, SpecError> {
    let p: &ProblemSection = &spec.problem;
    let state_min = ctx.vector::<NX>("problem.state_min", &p.state_min)?;
    let state_max = ctx.vector::<NX>("problem.state_max", &p.state_max)?;
    for i in 0..NX {
        if state_min[i] >= state_max[i] {
            return Err(ctx.err(
                format!("problem.state_min[{i}]"),
                format!(
                    "must be below problem.state_max[{i}] (got min {} >= max {})",
                    state_min[i], state_max[i]
                ),
            ));
        }
    }
    let u_min = ctx.vector::<NU>("problem.u_min", &p.u_min)?;
    let u_max = ctx.vector::<NU>("problem.u_max", &p.u_max)?;
    for i in 0..NU {
        if u_min[i] >= u_max[i] {
            return Err(ctx.err(
                format!("problem.u_min[{i}]"),
                format!(
                    "must be below problem.u_max[{i}] (got min {} >= max {})",
                    u_min[i], u_max[i]
                ),
            ));
        }
    }
    let state_box = BoxBounds::new(state_min, state_max);
    let x0 = ctx.vector::<NX>("problem.x0", &p.x0)?;
    if !state_box.contains(&x0) {
        return Err(ctx.err(
            "problem.x0",
            format!("{:?} lies outside the state box", p.x0),
        ));
    }
    let goal = ctx.vector::<NX>("problem.goal", &p.goal)?;
    if !state_box.contains(&goal) {
        return Err(ctx.err(
            "problem.goal",
            format!("{:?} lies outside the state box", p.goal),
        ));
    }
    let goal_tol = ctx.finite("problem.goal_tol", p.goal_tol)?;
    if goal_tol <= 0.0 {
        return Err(ctx.err("problem.goal_tol", format!("must be > 0 (got {goal_tol})")));
    }
    let dt = ctx.finite("problem.dt", p.dt)?;
    if dt <= 0.0 {
        return Err(ctx.err("problem.dt", format!("must be > 0 (got {dt})")));
    }
    let t_max = ctx.finite("problem.t_max", p.t_max)?;
    if t_max < dt {
        return Err(ctx.err(
            "problem.t_max",
            format!("must be at least problem.dt = {dt} (got {t_max})"),
        ));
    }
    let cost = match &p.cost_weights {
        None => RunningCost::control_energy(),
        Some(w) => {
            let weights = ctx.vector::<NU>("problem.cost_weights", w)?;
            if let Some(i) = (0..NU).find(|&i| weights[i] <= 0.0) {
                return Err(ctx.err(
                    format!("problem.cost_weights[{i}]"),
                    format!("must be > 0 (got {})", weights[i]),
                ));
            }
            RunningCost::ControlEnergy { weights }
        }
    };
    validate_integrator(ctx, &spec.integrator, &system)?;
    Ok(Problem {
        system,
        cost,
        x0,
        goal,
        goal_tol,
        state_box,
        control_box: BoxBounds::new(u_min, u_max),
        dt,
        t_max,
        integrator: spec.integrator,
    })
}

fn validate_integrator<const NX: usize, const NU: usize, S: System<NX, NU>>(
    ctx: &Ctx,
    kind: &IntegratorKind,
    system: &S,
) -> Result<(), SpecError> {
    match *kind {
        IntegratorKind::Dopri5 { rtol, atol } => {
            for (key, v) in [("integrator.rtol", rtol), ("integrator.atol", atol)] {
                if ctx.finite(key, v)? <= 0.0 {
                    return Err(ctx.err(key, format!("must be > 0 (got {v})")));
                }
            }
        }
        IntegratorKind::Rk4 { steps } => {
            if steps == 0 {
                return Err(ctx.err("integrator.steps", "must be at least 1"));
            }
        }
        IntegratorKind::Exact => {
            if system.linear_form().is_none() {
                return Err(ctx.err(
                    "integrator.kind",
                    format!(
                        "`exact` needs a linear system; `{}` is not linear",
                        system.name()
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn validate_planners(ctx: &Ctx, spec: &ProblemFile) -> Result<(), SpecError> {
    let p = &spec.problem;
    for (name, planner) in &spec.planners {
        let key = |k: &str| format!("planners.{name}.{k}");
        let mut p_values = vec![(key("prob_contr"), planner.prob_contr)];
        if let Some(s) = &planner.schedule {
            p_values.push((key("schedule.p_start"), s.p_start));
            p_values.push((key("schedule.p_end"), s.p_end));
            if s.ramp_nodes == Some(0) {
                return Err(ctx.err(key("schedule.ramp_nodes"), "must be at least 1"));
            }
        }
        for (k, v) in &p_values {
            let v = ctx.finite(k, *v)?;
            if !(0.0..=1.0).contains(&v) {
                return Err(ctx.err(
                    k.clone(),
                    format!("must be a probability in [0, 1] (got {v})"),
                ));
            }
        }
        if planner.max_iter == Some(0) {
            return Err(ctx.err(key("max_iter"), "must be at least 1"));
        }
        // p < 1 means some draws are integers: every control dimension needs one.
        let (p_key, p_min) = match &planner.schedule {
            Some(s) if s.p_start <= s.p_end => (key("schedule.p_start"), s.p_start),
            Some(s) => (key("schedule.p_end"), s.p_end),
            None => (key("prob_contr"), planner.prob_contr),
        };
        if p_min < 1.0 {
            for (i, (lo, hi)) in p.u_min.iter().zip(&p.u_max).enumerate() {
                if lo.ceil() > hi.floor() {
                    return Err(ctx.err(
                        p_key.clone(),
                        format!(
                            "is below 1, so integer controls are drawn, but there is no integer in \
                             [problem.u_min[{i}], problem.u_max[{i}]] = [{lo}, {hi}]"
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn validate_experiments(ctx: &Ctx, spec: &ProblemFile) -> Result<(), SpecError> {
    for (name, exp) in &spec.experiments {
        if exp.trials == 0 {
            return Err(ctx.err(format!("experiments.{name}.trials"), "must be at least 1"));
        }
        if let Some(list) = &exp.planners {
            if list.is_empty() {
                return Err(ctx.err(format!("experiments.{name}.planners"), "must not be empty"));
            }
            for (i, p) in list.iter().enumerate() {
                if !spec.planners.contains_key(p) {
                    return Err(ctx.err(
                        format!("experiments.{name}.planners[{i}]"),
                        format!("no planner `{p}` in [planners]"),
                    ));
                }
            }
        }
        if let Some(r) = exp.paper.as_ref().and_then(|p| p.success_rate)
            && !(0.0..=1.0).contains(&r)
        {
            return Err(ctx.err(
                format!("experiments.{name}.paper.success_rate"),
                format!("must be in [0, 1] (got {r})"),
            ));
        }
    }
    Ok(())
}

fn validate_checks(ctx: &Ctx, spec: &ProblemFile) -> Result<(), SpecError> {
    for (i, check) in spec.checks.iter().enumerate() {
        let key = |k: &str| format!("checks[{i}].{k}");
        let Some(exp) = spec.experiments.get(&check.experiment) else {
            return Err(ctx.err(
                key("experiment"),
                format!("no experiment `{}` in [experiments]", check.experiment),
            ));
        };
        let runs_planner = match &exp.planners {
            Some(list) => list.contains(&check.planner),
            None => spec.planners.contains_key(&check.planner),
        };
        if !runs_planner {
            return Err(ctx.err(
                key("planner"),
                format!(
                    "experiment `{}` does not run a planner `{}`",
                    check.experiment, check.planner
                ),
            ));
        }
        if check.min.is_none() && check.max.is_none() {
            return Err(ctx.err(key("min"), "a check needs `min`, `max` or both"));
        }
        for (k, v) in [("min", check.min), ("max", check.max)] {
            if let Some(v) = v {
                ctx.finite(&key(k), v)?;
            }
        }
        if let (Some(lo), Some(hi)) = (check.min, check.max)
            && lo > hi
        {
            return Err(ctx.err(key("min"), format!("{lo} is above max = {hi}")));
        }
    }
    Ok(())
}
