//! Validation of a parsed problem file into a typed problem.

use std::path::Path;
use std::sync::Arc;

use nalgebra::SVector;

use crate::bounds::BoxBounds;
use crate::cost::RunningCost;
use crate::error::SpecError;
use crate::expression::{ExpressionModel, ExpressionSource, ExpressionSystem};
use crate::integrator::IntegratorKind;
use crate::limits;
use crate::problem::{AnyProblem, EXPRESSION_DIMS, ExpressionProblem, Problem, expression_dims};
use crate::spec::{ProblemFile, ProblemSection, SystemSpec};
use crate::system::System;
use crate::systems::{BuiltinSystem, ParameterCheck};

mod experiments;
mod obstacles;

use experiments::{validate_checks, validate_experiments};

/// The file being validated, for error messages.
pub(crate) struct Ctx<'a> {
    file: &'a Path,
}

impl Ctx<'_> {
    /// The file being validated.
    pub(crate) fn file(&self) -> &Path {
        self.file
    }

    pub(crate) fn err(&self, key: impl Into<String>, reason: impl Into<String>) -> SpecError {
        SpecError::invalid(self.file, key, reason)
    }

    pub(crate) fn finite(&self, key: &str, v: f64) -> Result<f64, SpecError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be a finite number (got {v})")))
        }
    }

    /// `v`, checked finite and within ±`max` (the limit named by `limit`).
    pub(crate) fn bounded(
        &self,
        key: &str,
        v: f64,
        max: f64,
        limit: &str,
    ) -> Result<f64, SpecError> {
        let v = self.finite(key, v)?;
        if v.abs() > max {
            return Err(self.err(
                key,
                format!("|{v:e}| is beyond the limit of {max:e} ({limit}, see ocp::limits)"),
            ));
        }
        Ok(v)
    }

    /// [`Ctx::vector`], every entry within ±`max`.
    pub(crate) fn bounded_vector<const N: usize>(
        &self,
        key: &str,
        v: &[f64],
        max: f64,
        limit: &str,
    ) -> Result<SVector<f64, N>, SpecError> {
        let x = self.vector::<N>(key, v)?;
        for (i, x) in x.iter().enumerate() {
            self.bounded(&format!("{key}[{i}]"), *x, max, limit)?;
        }
        Ok(x)
    }

    pub(crate) fn vector<const N: usize>(
        &self,
        key: &str,
        v: &[f64],
    ) -> Result<SVector<f64, N>, SpecError> {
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

/// The range a system parameter must lie in.
#[derive(Clone, Copy)]
pub(crate) enum Range {
    /// Any finite value.
    Any,
    /// > 0.
    Positive,
    /// >= 0.
    NonNegative,
}

impl Ctx<'_> {
    /// `system.<name>`, checked finite and in `range`.
    pub(crate) fn param(&self, name: &str, v: f64, range: Range) -> Result<f64, SpecError> {
        let key = format!("system.{name}");
        let v = self.bounded(
            &key,
            v,
            limits::MAX_PARAMETER_MAGNITUDE,
            "MAX_PARAMETER_MAGNITUDE",
        )?;
        match range {
            Range::Positive if v <= 0.0 => Err(self.err(key, format!("must be > 0 (got {v})"))),
            Range::NonNegative if v < 0.0 => Err(self.err(key, format!("must be >= 0 (got {v})"))),
            _ => Ok(v),
        }
    }
}

/// Validate `spec` (read from `file`) into a typed problem and the indices of its plot plane.
pub(crate) fn validate(
    file: &Path,
    spec: &ProblemFile,
) -> Result<(AnyProblem, [usize; 2]), SpecError> {
    let ctx = Ctx { file };
    let problem = match &spec.system {
        SystemSpec::Expression {
            states,
            controls,
            parameters,
            dynamics,
            angles,
        } => {
            let parameters: Vec<(String, f64)> =
                parameters.iter().map(|(k, v)| (k.clone(), *v)).collect();
            let model = ExpressionModel::new(ExpressionSource {
                states,
                controls,
                parameters: &parameters,
                dynamics,
                angles,
            })
            .map_err(|e| ctx.err(format!("system.{}", e.key), e.reason))?;
            AnyProblem::Expression(expression_problem(&ctx, Arc::new(model), spec)?)
        }
        _ => builtin_problem(&ctx, spec)?,
    };
    let plane = validate_plot(&ctx, spec, &problem.state_names())?;
    validate_units(&ctx, spec, &problem.state_names(), problem.control_dim())?;
    validate_experiments(&ctx, spec)?;
    validate_checks(&ctx, spec)?;
    validate_best_horizon_bound(&ctx, spec)?;
    Ok((problem, plane))
}

macro_rules! define_builtin_problem {
    ([] $($ty:ident $spec:ident $module:ident $nx:literal $nu:literal,)*) => {
        /// The typed problem of a built-in system (its parameters checked by its file's
        /// [`BuiltinSystem::from_spec`]); an expression system is an error here (the caller
        /// handles it).
        fn builtin_problem(ctx: &Ctx, spec: &ProblemFile) -> Result<AnyProblem, SpecError> {
            let check = ParameterCheck::new(ctx);
            match &spec.system {
                $(SystemSpec::$ty(table) => {
                    let system = <crate::systems::$ty as BuiltinSystem<$nx, $nu>>::from_spec(
                        table, &check,
                    )?;
                    Ok(AnyProblem::$ty(typed(ctx, system, spec)?))
                })*
                SystemSpec::Expression { .. } => {
                    Err(ctx.err("system.kind", "an expression system is not a built-in"))
                }
            }
        }
    };
}
crate::builtin_systems!([define_builtin_problem]);

/// The typed problem of an expression system, by its dimensions.
fn expression_problem(
    ctx: &Ctx,
    model: Arc<ExpressionModel>,
    spec: &ProblemFile,
) -> Result<ExpressionProblem, SpecError> {
    let (nx, nu) = (model.nx(), model.nu());
    let unsupported = || {
        let dims = EXPRESSION_DIMS
            .iter()
            .map(|(x, u)| format!("({x}, {u})"))
            .collect::<Vec<_>>()
            .join(", ");
        ctx.err(
            "system.states",
            format!(
                "an expression system of {nx} state(s) and {nu} control(s) is not built: the \
                 (states, controls) pairs built are {dims} (each pair compiles every planner \
                 and reference once more; see ocp::EXPRESSION_DIMS)"
            ),
        )
    };
    macro_rules! dispatch {
        ($($variant:ident $x:literal $u:literal),*) => {
            match (nx, nu) {
                $(($x, $u) => {
                    let system = ExpressionSystem::<$x, $u>::new(model).ok_or_else(unsupported)?;
                    Ok(ExpressionProblem::$variant(typed(ctx, system, spec)?))
                })*
                _ => Err(unsupported()),
            }
        };
    }
    expression_dims!(dispatch)
}

/// `[plot] plane`: two distinct state names, resolved to indices (default the first two).
fn validate_plot(ctx: &Ctx, spec: &ProblemFile, names: &[&str]) -> Result<[usize; 2], SpecError> {
    let default = [0, 1.min(names.len().saturating_sub(1))];
    let Some(plane) = spec.plot.as_ref().and_then(|p| p.plane.as_ref()) else {
        return Ok(default);
    };
    if plane.len() != 2 {
        return Err(ctx.err(
            "plot.plane",
            format!(
                "expected 2 state names, got {}; the states are {}",
                plane.len(),
                quoted(names)
            ),
        ));
    }
    let mut idx = [0; 2];
    for (k, name) in plane.iter().enumerate() {
        idx[k] = names.iter().position(|n| n == name).ok_or_else(|| {
            ctx.err(
                format!("plot.plane[{k}]"),
                format!(
                    "`{name}` is not a state of this system; the states are {}",
                    quoted(names)
                ),
            )
        })?;
    }
    if idx[0] == idx[1] {
        return Err(ctx.err(
            "plot.plane[1]",
            format!(
                "must differ from plot.plane[0] (both `{}`); the states are {}",
                plane[1],
                quoted(names)
            ),
        ));
    }
    Ok(idx)
}

/// The longest unit string `[plot] units` and `control_units` accept.
const MAX_UNIT_CHARS: usize = 32;

/// `[plot] units` and `control_units`: units of known states, one per control, short and
/// printable.
fn validate_units(
    ctx: &Ctx,
    spec: &ProblemFile,
    names: &[&str],
    controls: usize,
) -> Result<(), SpecError> {
    let Some(plot) = spec.plot.as_ref() else {
        return Ok(());
    };
    let check = |key: String, unit: &str| {
        if unit.chars().count() > MAX_UNIT_CHARS || unit.chars().any(char::is_control) {
            Err(ctx.err(
                key,
                format!("a unit is at most {MAX_UNIT_CHARS} printable characters, got {unit:?}"),
            ))
        } else {
            Ok(())
        }
    };
    for (name, unit) in plot.units.iter().flatten() {
        if !names.contains(&name.as_str()) {
            return Err(ctx.err(
                format!("plot.units.{name}"),
                format!(
                    "`{name}` is not a state of this system; the states are {}",
                    quoted(names)
                ),
            ));
        }
        check(format!("plot.units.{name}"), unit)?;
    }
    if let Some(units) = &plot.control_units {
        if units.len() != controls {
            return Err(ctx.err(
                "plot.control_units",
                format!(
                    "expected {controls} unit(s), one per control, got {}",
                    units.len()
                ),
            ));
        }
        for (k, unit) in units.iter().enumerate() {
            check(format!("plot.control_units[{k}]"), unit)?;
        }
    }
    Ok(())
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn typed<const NX: usize, const NU: usize, S: System<NX, NU>>(
    ctx: &Ctx,
    system: S,
    spec: &ProblemFile,
) -> Result<Problem<NX, NU, S>, SpecError> {
    let p: &ProblemSection = &spec.problem;
    const STATE: (f64, &str) = (limits::MAX_STATE_MAGNITUDE, "MAX_STATE_MAGNITUDE");
    const CONTROL: (f64, &str) = (limits::MAX_CONTROL_MAGNITUDE, "MAX_CONTROL_MAGNITUDE");
    let state_min =
        ctx.bounded_vector::<NX>("problem.state_min", &p.state_min, STATE.0, STATE.1)?;
    let state_max =
        ctx.bounded_vector::<NX>("problem.state_max", &p.state_max, STATE.0, STATE.1)?;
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
    let u_min = ctx.bounded_vector::<NU>("problem.u_min", &p.u_min, CONTROL.0, CONTROL.1)?;
    let u_max = ctx.bounded_vector::<NU>("problem.u_max", &p.u_max, CONTROL.0, CONTROL.1)?;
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
    let x0 = ctx.bounded_vector::<NX>("problem.x0", &p.x0, STATE.0, STATE.1)?;
    if !state_box.contains(&x0) {
        return Err(ctx.err(
            "problem.x0",
            format!("{:?} lies outside the state box", p.x0),
        ));
    }
    let goal = ctx.bounded_vector::<NX>("problem.goal", &p.goal, STATE.0, STATE.1)?;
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
    // The farthest point of the box from the goal: if the ball reaches it, every state is a
    // goal state, the problem is trivial and no start outside the ball can be drawn.
    let farthest = (0..NX)
        .map(|i| {
            let d = (state_min[i] - goal[i])
                .abs()
                .max((state_max[i] - goal[i]).abs());
            d * d
        })
        .sum::<f64>()
        .sqrt();
    if goal_tol >= farthest {
        return Err(ctx.err(
            "problem.goal_tol",
            format!(
                "the goal ball of radius {goal_tol} covers the whole state box (its farthest \
                 corner is {farthest:.6} from the goal): every state would be a goal state"
            ),
        ));
    }
    let dt = ctx.finite("problem.dt", p.dt)?;
    if dt <= 0.0 {
        return Err(ctx.err("problem.dt", format!("must be > 0 (got {dt})")));
    }
    if dt < limits::MIN_DT {
        return Err(ctx.err(
            "problem.dt",
            format!(
                "{dt} s is below the smallest time step {:e} s (MIN_DT, see ocp::limits)",
                limits::MIN_DT
            ),
        ));
    }
    let t_max = ctx.finite("problem.t_max", p.t_max)?;
    for (key, v) in [("problem.dt", dt), ("problem.t_max", t_max)] {
        if v > limits::MAX_DURATION {
            return Err(ctx.err(
                key,
                format!(
                    "{v} s is beyond the limit of {:e} s (MAX_DURATION, see ocp::limits)",
                    limits::MAX_DURATION
                ),
            ));
        }
    }
    if t_max < dt {
        return Err(ctx.err(
            "problem.t_max",
            format!("must be at least problem.dt = {dt} (got {t_max})"),
        ));
    }
    let steps = ((t_max / dt) * (1.0 + 1e-12)).floor();
    let (max_steps, why) = if system.linear_form().is_some() {
        (
            limits::MAX_QP_HORIZON_STEPS,
            "MAX_QP_HORIZON_STEPS: for a linear system the QP's best horizon is searched over \
             N <= t_max / dt",
        )
    } else {
        (
            limits::MAX_HORIZON_STEPS,
            "MAX_HORIZON_STEPS: the planners' default iteration budget",
        )
    };
    if steps > max_steps as f64 {
        return Err(ctx.err(
            "problem.t_max",
            format!(
                "t_max / dt = {t_max} / {dt} = {steps:.0} steps is beyond the limit of \
                 {max_steps} ({why}; see ocp::limits)"
            ),
        ));
    }
    let energy = match &p.cost_weights {
        None => RunningCost::control_energy(),
        Some(w) => {
            let weights = ctx.vector::<NU>("problem.cost_weights", w)?;
            let (lo, hi) = limits::COST_WEIGHT_RANGE;
            if let Some(i) = (0..NU).find(|&i| !(lo..=hi).contains(&weights[i])) {
                return Err(ctx.err(
                    format!("problem.cost_weights[{i}]"),
                    format!(
                        "must be in [{lo:e}, {hi:e}] (COST_WEIGHT_RANGE, see ocp::limits; got {})",
                        weights[i]
                    ),
                ));
            }
            RunningCost::control_energy().with_energy_weights(weights)
        }
    };
    let cost = match p.time_weight {
        None => energy,
        Some(rho) => {
            let key = "problem.time_weight";
            let rho = ctx.finite(key, rho)?;
            if !(0.0..=limits::MAX_TIME_WEIGHT).contains(&rho) {
                return Err(ctx.err(
                    key,
                    format!(
                        "must be in [0, {:e}] (the weight of time in J = ∫ (time_weight + 1/2 Σ \
                         r_i u_i^2) dt; MAX_TIME_WEIGHT, see ocp::limits; got {rho})",
                        limits::MAX_TIME_WEIGHT
                    ),
                ));
            }
            energy.with_time_weight(rho)
        }
    };
    validate_integrator(ctx, &spec.integrator, &system)?;
    let obstacles =
        obstacles::validate_obstacles(ctx, spec, &system.state_names(), &x0, &goal, goal_tol)?;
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
        obstacles,
    })
}

fn validate_integrator<const NX: usize, const NU: usize, S: System<NX, NU>>(
    ctx: &Ctx,
    kind: &IntegratorKind,
    system: &S,
) -> Result<(), SpecError> {
    match *kind {
        IntegratorKind::Dopri5 { rtol, atol } => {
            let (lo, hi) = limits::DOPRI5_TOLERANCE_RANGE;
            for (key, v) in [("integrator.rtol", rtol), ("integrator.atol", atol)] {
                if ctx.finite(key, v)? <= 0.0 {
                    return Err(ctx.err(key, format!("must be > 0 (got {v})")));
                }
                if !(lo..=hi).contains(&v) {
                    return Err(ctx.err(
                        key,
                        format!(
                            "must be in [{lo:e}, {hi}] (DOPRI5_TOLERANCE_RANGE, see ocp::limits; \
                             got {v})"
                        ),
                    ));
                }
            }
        }
        IntegratorKind::Rk4 { steps } => {
            if steps == 0 {
                return Err(ctx.err("integrator.steps", "must be at least 1"));
            }
            if steps > limits::MAX_RK4_STEPS {
                return Err(ctx.err(
                    "integrator.steps",
                    format!(
                        "{steps} sub-steps per dt is beyond the limit of {} (MAX_RK4_STEPS, see \
                         ocp::limits)",
                        limits::MAX_RK4_STEPS
                    ),
                ));
            }
        }
        IntegratorKind::Exact => {
            if system.linear_form().is_none() {
                let why = if system.name() == "expression" {
                    "this expression system is not linear (a Jacobian entry depends on the \
                     state or the control, or the dynamics do not vanish at x = 0, u = 0)"
                        .to_string()
                } else {
                    format!("`{}` is not linear", system.name())
                };
                return Err(ctx.err(
                    "integrator.kind",
                    format!("`exact` needs a linear system; {why}"),
                ));
            }
        }
    }
    Ok(())
}

/// `[collision] best_horizon_max_steps`: 1 ..= MAX_GLOBAL_BEST_HORIZON_STEPS, and only with
/// obstacles.
fn validate_best_horizon_bound(ctx: &Ctx, spec: &ProblemFile) -> Result<(), SpecError> {
    let Some(n) = spec
        .collision
        .as_ref()
        .and_then(|c| c.best_horizon_max_steps)
    else {
        return Ok(());
    };
    let key = "collision.best_horizon_max_steps";
    if n == 0 {
        return Err(ctx.err(key, "must be at least 1"));
    }
    if n > limits::MAX_GLOBAL_BEST_HORIZON_STEPS {
        return Err(ctx.err(
            key,
            format!(
                "{n} steps is beyond the limit of {} (MAX_GLOBAL_BEST_HORIZON_STEPS, see \
                 ocp::limits: one branch and bound per N)",
                limits::MAX_GLOBAL_BEST_HORIZON_STEPS
            ),
        ));
    }
    if spec.obstacles.is_empty() {
        return Err(ctx.err(
            key,
            "applies among obstacles only (the file has no [[obstacles]]; without them the \
             best horizon is searched over N <= t_max / dt)",
        ));
    }
    Ok(())
}
