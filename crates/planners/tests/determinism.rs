//! Same seed, same result; the linear scan and the k-d tree grow identical trees.

mod common;

use common::{
    assert_trees_bitwise_equal, exact_duplicates, file_config, oscillator, oscillator_with,
    random_start,
};
use ocp::IntegratorKind;
use planners::{
    NearestKind, NoObserver, PaperPlanner, PlannerAlgorithm, PlannerSettings, Termination,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn both(
    problem: &ocp::Problem<2, 1, ocp::Oscillator>,
    settings: PlannerSettings,
) -> (
    PaperPlanner<2, 1, ocp::Oscillator>,
    PaperPlanner<2, 1, ocp::Oscillator>,
) {
    (
        PaperPlanner::new(problem, &settings.with_nearest(NearestKind::Linear)).unwrap(),
        PaperPlanner::new(problem, &settings.with_nearest(NearestKind::KdTree)).unwrap(),
    )
}

#[test]
fn same_seed_same_result_other_seed_other_result() {
    let (problem, _) = oscillator();
    let planner = PaperPlanner::new(&problem, &PlannerSettings::default()).unwrap();
    let t = Termination::iterations(1000);
    let a = planner.plan(7, &t, &mut NoObserver);
    let b = planner.plan(7, &t, &mut NoObserver);
    assert_eq!(a, b);
    assert_trees_bitwise_equal(&a.tree, &b.tree, "seed 7 twice");
    let c = planner.plan(8, &t, &mut NoObserver);
    assert_ne!(a.tree, c.tree);
}

/// The paper's start x0 = origin is an equilibrium: u = 0 children duplicate the root, and
/// siblings under the same integer control duplicate each other, so nearest-node ties are
/// frequent. Full 1000-iteration runs, 200 seeds, the exact integrator.
#[test]
fn linear_and_kd_trees_identical_from_the_origin() {
    let problem = oscillator_with(IntegratorKind::Exact);
    let (lin, kd) = both(&problem, PlannerSettings::default());
    let t = Termination::iterations(1000);
    let mut duplicates = 0;
    for seed in 0..200 {
        let a = lin.plan(seed, &t, &mut NoObserver);
        let b = kd.plan(seed, &t, &mut NoObserver);
        assert_trees_bitwise_equal(&a.tree, &b.tree, &format!("seed {seed}"));
        assert_eq!(a, b);
        duplicates += exact_duplicates(&a.tree);
    }
    eprintln!("exact duplicate states over 200 runs: {duplicates}");
    // The ties the test is about did happen.
    assert!(
        duplicates > 100,
        "only {duplicates} duplicate states in 200 runs"
    );
}

/// The problem file's own settings and integrator, and the coarse-to-fine schedule (p from
/// 0.1: mostly integer controls, so many duplicates), run to the end of their budget.
#[test]
fn linear_and_kd_trees_identical_with_the_file_configs() {
    let (problem, _) = oscillator();
    for name in ["paper", "paper-c2f"] {
        let config = file_config(name);
        assert_eq!(config.algorithm, PlannerAlgorithm::Paper, "{name}");
        let t = Termination {
            stop_at_first: false,
            ..config.termination
        };
        let (lin, kd) = both(&problem, config.settings);
        for seed in 0..30 {
            let a = lin.plan(seed, &t, &mut NoObserver);
            let b = kd.plan(seed, &t, &mut NoObserver);
            assert_trees_bitwise_equal(&a.tree, &b.tree, &format!("{name} seed {seed}"));
            assert_eq!(a, b);
        }
    }
}

#[test]
fn linear_and_kd_trees_identical_from_random_starts() {
    let problem = oscillator_with(IntegratorKind::Exact);
    let (lin, kd) = both(&problem, PlannerSettings::default());
    let t = Termination::iterations(1000);
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    for seed in 0..200 {
        let x0 = random_start(&problem, &mut rng);
        let a = lin.plan_from(&x0, seed, &t, &mut NoObserver);
        let b = kd.plan_from(&x0, seed, &t, &mut NoObserver);
        assert_trees_bitwise_equal(&a.tree, &b.tree, &format!("start {x0:?} seed {seed}"));
        assert_eq!(a, b);
    }
}

/// Long runs (20 000 iterations, p = 0.1 so most controls are integers and the origin's
/// u = 0 children pile up): many k-d splits with duplicates in the buckets.
#[test]
fn linear_and_kd_trees_identical_in_long_integer_heavy_runs() {
    let problem = oscillator_with(IntegratorKind::Exact);
    let settings = PlannerSettings {
        prob_contr: 0.1,
        ..PlannerSettings::default()
    };
    let (lin, kd) = both(&problem, settings);
    let t = Termination::iterations(20_000);
    for seed in 0..4 {
        let a = lin.plan(seed, &t, &mut NoObserver);
        let b = kd.plan(seed, &t, &mut NoObserver);
        assert_trees_bitwise_equal(&a.tree, &b.tree, &format!("seed {seed}"));
        assert!(a.tree.len() > 10_000);
    }
}
