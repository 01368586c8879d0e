//! `krrt-star` and `kfmt-star` on the shipped time-energy oscillators and planar double
//! integrators: every path they report is a valid ZOH path of the problem (re-simulated from
//! x0 with its controls, re-checked against the state box, the control bounds and the
//! obstacles at the checked instants, ending in the goal ball, at the reported cost) whose
//! cost is at least the reference optimum; they reach the free-time optimum without obstacles
//! and come within 2% of the certified optimum among the wall; bad settings and unsuitable systems are refused with
//! the key or the reason named.

use std::path::Path;

use ocp::{AnyProblem, Problem, System};
use planners::{
    NoObserver, PlanResult, PlannerAlgorithm, PlannerEntry, PlannerSettings, Registry,
    ShippedPlanner, Termination, trial_seed,
};
use reference::{QpOptions, Terminal, best_horizon};

/// The certified global optimum of problems/oscillator_obstacle.toml over N <= 40 (branch and
/// bound of the reference crate, `rrt-control reference oscillator_obstacle`): the lower end
/// of its bracket [3.23701853, 3.23701971], at N* = 23.
const OBSTACLE_LOWER: f64 = 3.237_018_53;
/// Its upper end (the incumbent's cost).
const OBSTACLE_UPPER: f64 = 3.237_019_71;

fn load(name: &str) -> ocp::ProblemDefinition {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems")
        .join(format!("{name}.toml"));
    ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn oscillator(name: &str) -> Problem<2, 1, ocp::Oscillator> {
    match load(name).problem {
        AnyProblem::Oscillator(p) => p,
        _ => panic!("{name} is not an oscillator problem"),
    }
}

/// The planner table `planner` of problem file `name`: its settings and termination.
fn table(name: &str, planner: &str) -> (PlannerAlgorithm, PlannerSettings, Termination) {
    let def = load(name);
    let max_iter = ocp::with_problem!(&def.problem, p => p.max_iter());
    let entry = PlannerEntry::parse(&def.spec.planners[planner], max_iter).unwrap();
    let settings = planners::registry::deserialize_settings(&entry.settings).unwrap();
    let algorithm = PlannerAlgorithm::from_name(&entry.algorithm).unwrap();
    (algorithm, settings, entry.termination)
}

/// Re-simulate `r`'s best path from x0 with its controls and the problem's propagator;
/// check every step against the state box, the obstacles (the stepper's checked instants)
/// and the control bounds, the end against the goal ball and the cost against the
/// reported one. Its cost.
fn check_path<const NX: usize, const NU: usize, S: System<NX, NU>>(
    p: &Problem<NX, NU, S>,
    r: &PlanResult<NX, NU>,
) -> Option<(f64, usize)> {
    let best = r.best.as_ref()?;
    let stepper = planners::Stepper::new(p).unwrap();
    let (mut x, mut s) = (p.x0, 0.0);
    for (k, u) in best.controls.iter().enumerate() {
        assert!(
            p.control_box.contains(u),
            "step {k}: control {u:?} out of bounds"
        );
        (x, s) = stepper
            .step(&x, s, u)
            .unwrap_or_else(|why| panic!("step {k} of the reported path: {why:?}"));
    }
    assert!(p.goal_reached(&x), "ends at {x:?}, outside the goal ball");
    assert!(
        (s - best.cost).abs() <= 1e-9 * best.cost,
        "re-simulated cost {s} against the reported {}",
        best.cost
    );
    // The reported path is the returned tree's path to the best node.
    let node = r.tree.node(best.node);
    assert!((node.x - x).norm() < 1e-9 && node.depth as usize == best.steps);
    Some((s, best.steps))
}

fn run(
    p: &Problem<2, 1, ocp::Oscillator>,
    (algorithm, settings, termination): (PlannerAlgorithm, PlannerSettings, Termination),
    seeds: u64,
) -> Vec<(f64, usize)> {
    let planner = ShippedPlanner::new(algorithm, p, &settings).unwrap();
    (0..seeds)
        .filter_map(|k| {
            let r = planner.plan(trial_seed(1, k), &termination, &mut NoObserver);
            check_path(p, &r)
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Without obstacles both reach the free-time optimum of the ZOH problem into the ball
/// (the QP's best horizon, N* = 13, J* = 2.1224) to 1e-3, and never beat it (the QP at the
/// path's own N is a lower bound on it).
#[test]
fn time_energy_oscillator_reaches_the_free_time_optimum() {
    let p = oscillator("oscillator_time_energy");
    let best = best_horizon(
        &p,
        40,
        Terminal::goal_ball(p.goal_tol),
        QpOptions::default(),
    )
    .unwrap();
    let j_star = best.cost.unwrap();
    for planner in ["krrt-star", "kfmt-star"] {
        let paths = run(&p, table("oscillator_time_energy", planner), 5);
        assert_eq!(paths.len(), 5, "{planner}: every seed solves");
        for &(c, n) in &paths {
            let own =
                reference::solve_qp(&p, n, Terminal::goal_ball(p.goal_tol), QpOptions::default())
                    .unwrap()
                    .cost
                    .unwrap();
            assert!(
                c >= own * (1.0 - 1e-9),
                "{planner}: {c} below the QP at N = {n}: {own}"
            );
            assert!(c >= j_star * (1.0 - 1e-9));
            assert!(
                c / j_star <= 1.001,
                "{planner}: ratio {} (N = {n})",
                c / j_star
            );
        }
        eprintln!("{planner}: {paths:?} against J* = {j_star}");
    }
}

/// Among the wall: valid paths, never below the certified lower bound; both medians within
/// 2% of the certified optimum (kfmt-star: 6 informed batches, cost-to-go near sets).
#[test]
fn obstacle_oscillator_comes_within_two_percent_of_the_certified_optimum() {
    let p = oscillator("oscillator_obstacle");
    for planner in ["krrt-star", "kfmt-star"] {
        let paths = run(&p, table("oscillator_obstacle", planner), 5);
        assert_eq!(paths.len(), 5, "{planner}: every seed solves");
        for &(c, n) in &paths {
            assert!(
                c >= OBSTACLE_LOWER,
                "{planner}: {c} (N = {n}) below the certified bound"
            );
        }
        let ratios: Vec<f64> = paths.iter().map(|(c, _)| c / OBSTACLE_UPPER).collect();
        eprintln!("{planner}: {paths:?}, ratios {ratios:?}");
        let m = median(ratios);
        assert!(m <= 1.02, "{planner}: median ratio {m}");
    }
}

/// The certified global optima of problems/double_integrator_2d_forest.toml (13.72024989 at
/// N* = 10) and problems/double_integrator_2d_bugtrap.toml (9.97357547 at N* = 15), less their
/// brackets' width (at most 1e-6 relative): lower bounds on every collision-free path of any
/// N (`compare double_integrator_2d_forest`, `compare double_integrator_2d_bugtrap`).
const PLANAR_LOWER: [(&str, f64); 2] = [
    ("double_integrator_2d_forest", 13.720_249_89 * (1.0 - 1e-6)),
    ("double_integrator_2d_bugtrap", 9.973_575_47 * (1.0 - 1e-6)),
];

/// The planar double integrators (4 states, 2 controls, an expression system) among their
/// obstacles, with the files' tables: every path is a valid ZOH path of the problem
/// (re-simulated and re-checked) and costs at least the certified global optimum.
#[test]
fn planar_double_integrator_paths_are_valid_and_above_the_certified_optimum() {
    for (name, lower) in PLANAR_LOWER {
        let AnyProblem::Expression(ocp::ExpressionProblem::X4U2(p)) = load(name).problem else {
            panic!("{name} is a 4-state, 2-control expression problem")
        };
        assert!(!p.obstacles.is_empty());
        for planner in ["krrt-star", "kfmt-star"] {
            let (algorithm, settings, termination) = table(name, planner);
            let built = ShippedPlanner::new(algorithm, &p, &settings).unwrap();
            for k in 0..2 {
                let r = built.plan(trial_seed(1, k), &termination, &mut NoObserver);
                let (c, n) = check_path(&p, &r)
                    .unwrap_or_else(|| panic!("{name} {planner} seed {k}: no path"));
                assert!(
                    c >= lower,
                    "{name} {planner}: {c} (N = {n}) below the certified optimum {lower}"
                );
                eprintln!(
                    "{name} {planner} seed {k}: J {c} (N = {n}), ratio {}",
                    c / lower
                );
            }
        }
    }
}

/// A table through the registry, as the comparison builds it, on `problem`: the error.
fn build_error(problem: &AnyProblem, table: &str) -> planners::SettingsError {
    let table: toml::Table = table.parse().unwrap();
    let entry = PlannerEntry::parse(&table, 100).unwrap();
    Registry::shipped().build(&entry, problem).unwrap_err()
}

/// Problems these planners cannot plan are refused naming the planner and the reason; the
/// steering's time weight is required with an energy-only cost and refused otherwise.
#[test]
fn unsuitable_problems_are_refused() {
    let pendulum = load_any("pendulum");
    let e = build_error(&pendulum, "algorithm = \"krrt-star\"");
    assert_eq!(e.key.as_deref(), Some("algorithm"));
    assert!(
        e.reason.contains("`krrt-star` cannot plan this problem"),
        "{e}"
    );
    assert!(e.reason.contains("not linear"), "{e}");
    // The paper's oscillator is linear but energy-only.
    let energy = load_any("oscillator");
    let e = build_error(&energy, "algorithm = \"kfmt-star\"");
    assert_eq!(e.key.as_deref(), Some("steering.time_weight"));
    assert!(e.reason.contains("is required by `kfmt-star`"), "{e}");
    assert!(
        Registry::shipped()
            .build(
                &PlannerEntry::parse(
                    &"algorithm = \"kfmt-star\"\nsteering = { time_weight = 1.0 }"
                        .parse()
                        .unwrap(),
                    100
                )
                .unwrap(),
                &energy
            )
            .is_ok()
    );
    let timed = load_any("oscillator_time_energy");
    let e = build_error(
        &timed,
        "algorithm = \"krrt-star\"\nsteering = { time_weight = 2.0 }",
    );
    assert_eq!(e.key.as_deref(), Some("steering.time_weight"));
    // An inexact integrator: the edges would not end at their targets.
    let mut rk4 = oscillator("oscillator_time_energy");
    rk4.integrator = ocp::IntegratorKind::Rk4 { steps: 1 };
    let e = build_error(&AnyProblem::Oscillator(rk4), "algorithm = \"krrt-star\"");
    assert!(e.reason.contains("exact integrator"), "{e}");
    // Not controllable in one step (2 states, 1 control).
    let e = build_error(
        &timed,
        "algorithm = \"krrt-star\"\nsteering = { max_steps = 1 }",
    );
    assert!(e.reason.contains("not controllable in 1 steps"), "{e}");
    // Bad values name their key through the registry too.
    for (table, key) in [
        ("steering = { k = 0.0 }", "steering.k"),
        ("steering = { radius = -1.0 }", "steering.radius"),
        ("steering = { samples = 100000000 }", "steering.samples"),
        ("steering = { kk = 1.0 }", "steering.kk"),
    ] {
        let e = build_error(&timed, &format!("algorithm = \"kfmt-star\"\n{table}"));
        assert_eq!(e.key.as_deref(), Some(key), "{e}");
    }
}

fn load_any(name: &str) -> AnyProblem {
    load(name).problem
}
