//! `[planners.NAME]` tables of problem files, read the way the comparison reads them: the
//! file through `ocp::parse_problem` (which keeps planner tables as written), the table
//! through `PlannerEntry::parse` (algorithm, polish, termination) and the rest through
//! `Registry::build` (the algorithm's settings, validated against the problem). A bad value
//! is an error naming its key relative to the planner table.
//!
//! These are the checks of the former ocp validation of planner tables
//! (crates/ocp/src/validate/planners.rs before issue 11), with keys now relative to the
//! table (`sst.max_steps`, not `planners.p.sst.max_steps`) and `goal_connection = 0` an
//! error everywhere.

use std::path::Path;

use ocp::{AnyProblem, with_problem};
use planners::registry::deserialize_settings;
use planners::{
    AoRrtParams, PlannerEntry, PlannerSettings, Registry, SettingsError, SstParams, Termination,
};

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

/// The van der Pol oscillator in place of the linear one (same boxes and goal).
fn van_der_pol() -> String {
    BASE.replace(
        "kind = \"oscillator\"\nomega = 1.0",
        "kind = \"van-der-pol\"\nmu = 1.0",
    )
}

/// problems/pendulum.toml (a nonlinear system).
fn pendulum() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/pendulum.toml");
    std::fs::read_to_string(path).unwrap()
}

/// floor(t_max / dt) of the problem.
fn max_iter(problem: &AnyProblem) -> usize {
    with_problem!(problem, p => p.max_iter())
}

fn parse(base: &str, planners: &str) -> ocp::ProblemDefinition {
    ocp::parse_problem(Path::new("t.toml"), &format!("{base}\n{planners}"))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Parse, split and build planner `name` of the file `base` + `planners`.
fn build_in(base: &str, planners: &str, name: &str) -> Result<PlannerEntry, SettingsError> {
    let def = parse(base, planners);
    let table = &def.spec.planners[name];
    let entry = PlannerEntry::parse(table, max_iter(&def.problem))?;
    Registry::shipped().build(&entry, &def.problem)?;
    Ok(entry)
}

/// The key and reason of planner `p`'s error.
fn err_key(base: &str, planners: &str) -> (String, String) {
    let e = build_in(base, planners, "p").expect_err("invalid");
    (e.key.clone().unwrap_or_default(), e.reason)
}

#[test]
fn new_algorithms_and_tables_parse() {
    let text = r#"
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
"#;
    let def = parse(BASE, text);
    let ao_entry = build_in(BASE, text, "ao").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ao_entry.algorithm, "ao-rrt");
    assert!(!ao_entry.polish);
    assert_eq!(ao_entry.termination, Termination::iterations(1000));
    let ao: PlannerSettings = deserialize_settings(&ao_entry.settings).unwrap();
    assert_eq!((ao.goal_bias, ao.controls_per_extension), (0.05, 4));
    assert_eq!((ao.fixed_horizon, ao.time_weight), (Some(1.8), Some(2.0)));
    let a = ao.ao_rrt.expect("table");
    assert_eq!((a.cost_weight, a.c_max), (0.5, Some(3.0)));
    assert_eq!(ao.sst, None);
    let s_entry = build_in(BASE, text, "s").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s_entry.algorithm, "sst");
    let s: PlannerSettings = deserialize_settings(&s_entry.settings).unwrap();
    let t = s.sst.expect("table");
    assert_eq!(
        (t.selection_radius, t.pruning_radius, t.max_steps),
        (0.3, 0.05, 3)
    );
    assert_eq!(t.cost_weight, None);
    assert_eq!(s.goal_bias, 0.0);
    assert_eq!(s.controls_per_extension, 1);
    assert_eq!(s.ao_rrt, None);
    // Omitted parameters of a table take their defaults.
    let partial: PlannerSettings =
        deserialize_settings(&"sst = { max_steps = 2 }".parse().unwrap()).unwrap();
    assert_eq!(
        partial.sst,
        Some(SstParams {
            max_steps: 2,
            ..SstParams::default()
        })
    );
    let partial: PlannerSettings =
        deserialize_settings(&"ao_rrt = { c_max = 2.0 }".parse().unwrap()).unwrap();
    assert_eq!(
        partial.ao_rrt,
        Some(AoRrtParams {
            c_max: Some(2.0),
            ..AoRrtParams::default()
        })
    );
    // The file keeps both tables as written.
    assert_eq!(def.spec.planners.len(), 2);
}

#[test]
fn bad_values_name_their_key() {
    let cases = [
        (
            "algorithm = \"paper\"\ngoal_bias = 1.5",
            "goal_bias",
            "probability",
        ),
        (
            "algorithm = \"paper\"\ncontrols_per_extension = 0",
            "controls_per_extension",
            "1..=",
        ),
        (
            "algorithm = \"paper\"\nfixed_horizon = 1.85",
            "fixed_horizon",
            "whole number",
        ),
        (
            "algorithm = \"paper\"\nfixed_horizon = -1.0",
            "fixed_horizon",
            "> 0",
        ),
        (
            "algorithm = \"paper\"\ntime_weight = 1.0",
            "time_weight",
            "fixed_horizon",
        ),
        (
            "algorithm = \"paper\"\nfixed_horizon = 1.8\ntime_weight = -1.0",
            "time_weight",
            ">= 0",
        ),
        (
            "algorithm = \"sst\"\nheuristic = \"incumbent-horizon\"",
            "heuristic",
            "\"ao-rrt\"",
        ),
        (
            "algorithm = \"ao-rrt\"\nfixed_horizon = 1.8\nheuristic = \"incumbent-horizon\"",
            "heuristic",
            "free horizon",
        ),
        (
            "algorithm = \"sst\"\ngoal_connection = 0",
            "goal_connection",
            "1..=1000",
        ),
        (
            "algorithm = \"paper\"\ngoal_connection = 0",
            "goal_connection",
            "1..=1000",
        ),
        (
            "algorithm = \"sst\"\ngoal_connection = 1001",
            "goal_connection",
            "1..=1000",
        ),
        ("algorithm = \"paper\"\nsst = {}", "sst", "\"sst\""),
        ("algorithm = \"sst\"\nao_rrt = {}", "ao_rrt", "\"ao-rrt\""),
        (
            "algorithm = \"ao-rrt\"\nao_rrt = { c_max = 0.0 }",
            "ao_rrt.c_max",
            "> 0",
        ),
        (
            "algorithm = \"ao-rrt\"\nao_rrt = { cost_weight = -1.0 }",
            "ao_rrt.cost_weight",
            ">= 0",
        ),
        (
            "algorithm = \"sst\"\nsst = { pruning_radius = -0.1 }",
            "sst.pruning_radius",
            ">= 0",
        ),
        (
            "algorithm = \"sst\"\nsst = { selection_radius = nan }",
            "sst.selection_radius",
            "finite",
        ),
        (
            "algorithm = \"sst\"\nsst = { max_steps = 0 }",
            "sst.max_steps",
            "1..=",
        ),
        (
            "algorithm = \"sst\"\nsst = { cost_weight = -2.0 }",
            "sst.cost_weight",
            ">= 0",
        ),
        // The probabilities and the keys every planner has.
        (
            "algorithm = \"paper\"\nprob_contr = 1.5",
            "prob_contr",
            "probability",
        ),
        (
            "algorithm = \"paper\"\nschedule = { p_start = -0.1, p_end = 0.9 }",
            "schedule.p_start",
            "probability",
        ),
        (
            "algorithm = \"paper\"\nschedule = { p_start = 0.1, p_end = 0.9, ramp_nodes = 0 }",
            "schedule.ramp_nodes",
            "at least 1",
        ),
        ("algorithm = \"paper\"\nmax_iter = 0", "max_iter", "1..="),
        ("prob_contr = 0.5", "algorithm", "missing"),
        (
            "algorithm = \"rrt-star\"",
            "algorithm",
            "known: paper, ao-rrt, sst",
        ),
    ];
    for (body, key, reason) in cases {
        let (k, r) = err_key(BASE, &format!("[planners.p]\n{body}"));
        assert_eq!(k, key, "{body}: {r}");
        assert!(r.contains(reason), "{body}: {r}");
    }
    // Unknown keys, in the table and in a sub-table, are errors naming them.
    let (k, r) = err_key(
        BASE,
        "[planners.p]\nalgorithm = \"sst\"\nsst = { radius = 1.0 }",
    );
    assert_eq!(k, "sst.radius", "{r}");
    assert!(r.contains("unknown field"), "{r}");
    let (k, _) = err_key(BASE, "[planners.p]\nalgorithm = \"sst\"\ngoal_bais = 0.1");
    assert_eq!(k, "goal_bais");
    // 1.8 s of 0.1 s is 18 steps despite rounding.
    assert!(
        build_in(
            BASE,
            "[planners.p]\nalgorithm = \"paper\"\nfixed_horizon = 1.8",
            "p"
        )
        .is_ok()
    );
}

/// p < 1 draws integer controls: a control box without an integer is an error naming the
/// probability; p = 1 needs none.
#[test]
fn integer_controls_need_an_integer_in_the_box() {
    let narrow = BASE
        .replace("u_min = [-2.0]", "u_min = [0.2]")
        .replace("u_max = [2.0]", "u_max = [0.7]");
    let (k, r) = err_key(
        &narrow,
        "[planners.p]\nalgorithm = \"paper\"\nprob_contr = 0.5",
    );
    assert_eq!(k, "prob_contr", "{r}");
    assert!(r.contains("no integer"), "{r}");
    assert!(
        build_in(
            &narrow,
            "[planners.p]\nalgorithm = \"sst\"\nprob_contr = 1.0",
            "p"
        )
        .is_ok()
    );
}

/// The goal connection is the exact steering of linear dynamics and the incumbent-horizon
/// heuristic the step Gramian's bound: on a nonlinear system (van der Pol, the pendulum)
/// each key is named with the reason, by `Registry::build`.
#[test]
fn goal_connection_and_heuristic_need_a_linear_system() {
    let connect = "[planners.p]\nalgorithm = \"sst\"\ngoal_connection = 8";
    let heuristic = "[planners.p]\nalgorithm = \"ao-rrt\"\nheuristic = \"incumbent-horizon\"";
    assert!(build_in(BASE, connect, "p").is_ok());
    assert!(build_in(BASE, heuristic, "p").is_ok());
    for (name, base) in [("van der Pol", van_der_pol()), ("pendulum", pendulum())] {
        let (k, r) = err_key(&base, connect);
        assert_eq!(k, "goal_connection", "{name}: {r}");
        assert!(r.contains("linear"), "{name}: {r}");
        let (k, r) = err_key(&base, heuristic);
        assert_eq!(k, "heuristic", "{name}: {r}");
        assert!(r.contains("linear"), "{name}: {r}");
        // The same tables without those keys build.
        let plain = "[planners.p]\nalgorithm = \"sst\"\nprob_contr = 0.5";
        assert!(build_in(&base, plain, "p").is_ok(), "{name}");
    }
}

/// Every planner table of every shipped problem file builds for its problem.
#[test]
fn every_shipped_planner_table_builds() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems");
    let registry = Registry::shipped();
    let mut built = 0;
    for file in std::fs::read_dir(dir).unwrap() {
        let path = file.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
        for (name, table) in &def.spec.planners {
            let entry = PlannerEntry::parse(table, max_iter(&def.problem))
                .unwrap_or_else(|e| panic!("{}: planners.{name}: {e}", path.display()));
            registry
                .build(&entry, &def.problem)
                .unwrap_or_else(|e| panic!("{}: planners.{name}: {e}", path.display()));
            built += 1;
        }
    }
    assert!(built >= 10, "{built} planner tables");
}
