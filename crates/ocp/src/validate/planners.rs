//! Validation of `[planners.NAME]` tables.

use super::Ctx;
use crate::error::SpecError;
use crate::spec::{PlannerAlgorithm, PlannerSpec, ProblemFile, RankingHeuristic};

/// Most steps `sst.max_steps` may hold one control for.
pub(crate) const MAX_SST_STEPS: u32 = 1000;

/// Most steps a `goal_connection` may take.
pub(crate) const MAX_GOAL_CONNECTION: u32 = 1000;

pub(crate) fn validate_planners(ctx: &Ctx, spec: &ProblemFile) -> Result<(), SpecError> {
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
        validate_options(ctx, planner, p.dt, &key)?;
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

/// The keys beyond the paper's: goal bias, best-of-k, fixed horizon, per-algorithm tables.
fn validate_options(
    ctx: &Ctx,
    planner: &PlannerSpec,
    dt: f64,
    key: &dyn Fn(&str) -> String,
) -> Result<(), SpecError> {
    let bias = ctx.finite(&key("goal_bias"), planner.goal_bias)?;
    if !(0.0..=1.0).contains(&bias) {
        return Err(ctx.err(
            key("goal_bias"),
            format!("must be a probability in [0, 1] (got {bias})"),
        ));
    }
    if planner.controls_per_extension == 0 {
        return Err(ctx.err(key("controls_per_extension"), "must be at least 1"));
    }
    if let Some(t) = planner.fixed_horizon {
        let t = ctx.finite(&key("fixed_horizon"), t)?;
        if t <= 0.0 {
            return Err(ctx.err(key("fixed_horizon"), format!("must be > 0 s (got {t})")));
        }
        let n = t / dt;
        if (n - n.round()).abs() > 1e-9 * n.abs() || n.round() < 1.0 {
            return Err(ctx.err(
                key("fixed_horizon"),
                format!(
                    "must be a whole number of steps of problem.dt = {dt} (got {t} s = {n} steps)"
                ),
            ));
        }
    }
    if let Some(w) = planner.time_weight {
        let w = ctx.finite(&key("time_weight"), w)?;
        if w < 0.0 {
            return Err(ctx.err(key("time_weight"), format!("must be >= 0 (got {w})")));
        }
        if planner.fixed_horizon.is_none() {
            return Err(ctx.err(
                key("time_weight"),
                "applies only with fixed_horizon (time is part of the state only then)",
            ));
        }
    }
    if let Some(m) = planner.goal_connection
        && !(1..=MAX_GOAL_CONNECTION).contains(&m)
    {
        return Err(ctx.err(
            key("goal_connection"),
            format!("must be in 1..={MAX_GOAL_CONNECTION} steps (got {m})"),
        ));
    }
    if planner.heuristic != RankingHeuristic::None {
        if planner.algorithm != PlannerAlgorithm::AoRrt {
            return Err(ctx.err(
                key("heuristic"),
                format!(
                    "applies to algorithm \"ao-rrt\" (its cost coordinate carries the ranking), \
                     not \"{}\"",
                    planner.algorithm.name()
                ),
            ));
        }
        if planner.fixed_horizon.is_some() {
            return Err(ctx.err(
                key("heuristic"),
                "applies to a free horizon; with fixed_horizon the cost-to-go bound at T already \
                 ranks nodes",
            ));
        }
    }
    let wrong = |table: &str, algorithm: &str| {
        ctx.err(
            key(table),
            format!(
                "is the parameter table of algorithm \"{algorithm}\", but this planner's algorithm is \"{}\"",
                planner.algorithm.name()
            ),
        )
    };
    if let Some(a) = &planner.ao_rrt {
        if planner.algorithm != PlannerAlgorithm::AoRrt {
            return Err(wrong("ao_rrt", "ao-rrt"));
        }
        let k = key("ao_rrt.cost_weight");
        let w = ctx.finite(&k, a.cost_weight)?;
        if w < 0.0 {
            return Err(ctx.err(k, format!("must be >= 0 (got {w})")));
        }
        if let Some(c) = a.c_max {
            let k = key("ao_rrt.c_max");
            let c = ctx.finite(&k, c)?;
            if c <= 0.0 {
                return Err(ctx.err(k, format!("must be > 0 (got {c})")));
            }
        }
    }
    if let Some(s) = &planner.sst {
        if planner.algorithm != PlannerAlgorithm::Sst {
            return Err(wrong("sst", "sst"));
        }
        for (name, v) in [
            ("sst.selection_radius", s.selection_radius),
            ("sst.pruning_radius", s.pruning_radius),
        ] {
            let k = key(name);
            let v = ctx.finite(&k, v)?;
            if v < 0.0 {
                return Err(ctx.err(k, format!("must be >= 0 (got {v})")));
            }
        }
        if !(1..=MAX_SST_STEPS).contains(&s.max_steps) {
            return Err(ctx.err(
                key("sst.max_steps"),
                format!("must be in 1..={MAX_SST_STEPS} (got {})", s.max_steps),
            ));
        }
        if let Some(w) = s.cost_weight {
            let k = key("sst.cost_weight");
            let w = ctx.finite(&k, w)?;
            if w < 0.0 {
                return Err(ctx.err(k, format!("must be >= 0 (got {w})")));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    const BASE: &str = r#"
[system]
kind = "oscillator"
omega = 1.0
[problem]
x0 = [0.0, 0.0]
goal = [1.0, 1.0]
goal_tol = 0.1
state_min = [-2.0, -2.0]
state_max = [2.0, 2.0]
u_min = [-2.0]
u_max = [2.0]
dt = 0.1
t_max = 100.0
"#;

    fn parse(planner: &str) -> Result<crate::ProblemDefinition, crate::SpecError> {
        crate::parse_problem(Path::new("t.toml"), &format!("{BASE}\n{planner}"))
    }

    fn err_key(planner: &str) -> (String, String) {
        let e = parse(planner).expect_err("invalid");
        (e.key.clone(), e.reason.clone())
    }

    #[test]
    fn new_algorithms_and_tables_parse() {
        let def = parse(
            r#"
[planners.ao]
algorithm = "ao-rrt"
goal_bias = 0.05
controls_per_extension = 4
fixed_horizon = 1.8
time_weight = 2.0
ao_rrt = { cost_weight = 0.5, c_max = 3.0 }
[planners.s]
algorithm = "sst"
[planners.s.sst]
selection_radius = 0.3
pruning_radius = 0.05
max_steps = 3
"#,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let ao = &def.spec.planners["ao"];
        assert_eq!(ao.algorithm, crate::spec::PlannerAlgorithm::AoRrt);
        assert_eq!((ao.goal_bias, ao.controls_per_extension), (0.05, 4));
        assert_eq!((ao.fixed_horizon, ao.time_weight), (Some(1.8), Some(2.0)));
        let a = ao.ao_rrt.expect("table");
        assert_eq!((a.cost_weight, a.c_max), (0.5, Some(3.0)));
        let s = &def.spec.planners["s"];
        let t = s.sst.expect("table");
        assert_eq!(
            (t.selection_radius, t.pruning_radius, t.max_steps),
            (0.3, 0.05, 3)
        );
        assert_eq!(t.cost_weight, None);
        assert_eq!(s.goal_bias, 0.0);
        assert_eq!(s.controls_per_extension, 1);
    }

    #[test]
    fn bad_values_name_their_key() {
        let cases = [
            (
                "algorithm = \"paper\"\ngoal_bias = 1.5",
                "planners.p.goal_bias",
                "probability",
            ),
            (
                "algorithm = \"paper\"\ncontrols_per_extension = 0",
                "planners.p.controls_per_extension",
                "at least 1",
            ),
            (
                "algorithm = \"paper\"\nfixed_horizon = 1.85",
                "planners.p.fixed_horizon",
                "whole number",
            ),
            (
                "algorithm = \"paper\"\nfixed_horizon = -1.0",
                "planners.p.fixed_horizon",
                "> 0",
            ),
            (
                "algorithm = \"paper\"\ntime_weight = 1.0",
                "planners.p.time_weight",
                "fixed_horizon",
            ),
            (
                "algorithm = \"paper\"\nfixed_horizon = 1.8\ntime_weight = -1.0",
                "planners.p.time_weight",
                ">= 0",
            ),
            (
                "algorithm = \"sst\"\nheuristic = \"incumbent-horizon\"",
                "planners.p.heuristic",
                "\"ao-rrt\"",
            ),
            (
                "algorithm = \"ao-rrt\"\nfixed_horizon = 1.8\nheuristic = \"incumbent-horizon\"",
                "planners.p.heuristic",
                "free horizon",
            ),
            (
                "algorithm = \"sst\"\ngoal_connection = 0",
                "planners.p.goal_connection",
                "1..=1000",
            ),
            (
                "algorithm = \"paper\"\nsst = {}",
                "planners.p.sst",
                "\"sst\"",
            ),
            (
                "algorithm = \"sst\"\nao_rrt = {}",
                "planners.p.ao_rrt",
                "\"ao-rrt\"",
            ),
            (
                "algorithm = \"ao-rrt\"\nao_rrt = { c_max = 0.0 }",
                "planners.p.ao_rrt.c_max",
                "> 0",
            ),
            (
                "algorithm = \"ao-rrt\"\nao_rrt = { cost_weight = -1.0 }",
                "planners.p.ao_rrt.cost_weight",
                ">= 0",
            ),
            (
                "algorithm = \"sst\"\nsst = { pruning_radius = -0.1 }",
                "planners.p.sst.pruning_radius",
                ">= 0",
            ),
            (
                "algorithm = \"sst\"\nsst = { selection_radius = nan }",
                "planners.p.sst.selection_radius",
                "finite",
            ),
            (
                "algorithm = \"sst\"\nsst = { max_steps = 0 }",
                "planners.p.sst.max_steps",
                "1..=",
            ),
            (
                "algorithm = \"sst\"\nsst = { cost_weight = -2.0 }",
                "planners.p.sst.cost_weight",
                ">= 0",
            ),
        ];
        for (body, key, reason) in cases {
            let (k, r) = err_key(&format!("[planners.p]\n{body}"));
            assert_eq!(k, key, "{body}: {r}");
            assert!(r.contains(reason), "{body}: {r}");
        }
        // Unknown keys in a sub-table are parse errors.
        let e = parse("[planners.p]\nalgorithm = \"sst\"\nsst = { radius = 1.0 }")
            .expect_err("unknown");
        assert!(e.to_string().contains("radius"), "{e}");
        // 1.8 s of 0.1 s is 18 steps despite rounding.
        assert!(parse("[planners.p]\nalgorithm = \"paper\"\nfixed_horizon = 1.8").is_ok());
    }

    /// The goal connection is the exact steering of linear dynamics: on a nonlinear system
    /// the key is named with the reason.
    #[test]
    fn goal_connection_needs_a_linear_system() {
        assert!(parse("[planners.p]\nalgorithm = \"sst\"\ngoal_connection = 8").is_ok());
        let vdp = BASE.replace(
            "kind = \"oscillator\"\nomega = 1.0",
            "kind = \"van-der-pol\"\nmu = 1.0",
        );
        let e = crate::parse_problem(
            Path::new("t.toml"),
            &format!("{vdp}\n[planners.p]\nalgorithm = \"sst\"\ngoal_connection = 8"),
        )
        .expect_err("nonlinear");
        assert_eq!(e.key, "planners.p.goal_connection");
        assert!(e.reason.contains("linear"), "{}", e.reason);
        let e = crate::parse_problem(
            Path::new("t.toml"),
            &format!(
                "{vdp}\n[planners.p]\nalgorithm = \"ao-rrt\"\nheuristic = \"incumbent-horizon\""
            ),
        )
        .expect_err("nonlinear");
        assert_eq!(e.key, "planners.p.heuristic");
    }
}
