//! The lower-bound invariant: the tree's paths are zero-order-hold trajectories with the
//! problem's dt, admissible controls, states in the box and an end in the goal ball, so the
//! QP optimum at the same N and goal ball bounds every tree path of N steps from below (up to
//! the planner's dopri5 integration error).

mod common;

use common::paper_problem;
use rand::{Rng, SeedableRng};
use reference::{QpCache, QpOptions, Terminal};

/// Plans until `successes` runs found a path; checks J_tree >= J*_QP(N) - 1e-6 for each and
/// returns (runs, min and mean of J_tree / J*_QP over the runs with J*_QP > 1e-3).
fn check_invariant(
    problem: &ocp::Problem<2, 1, ocp::Oscillator>,
    successes: usize,
    starts: &mut dyn FnMut(u64) -> nalgebra::Vector2<f64>,
    experiment_seed: u64,
) -> (usize, f64, f64) {
    let def_spec = ocp::load_problem(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../problems/oscillator.toml"),
    )
    .unwrap()
    .spec;
    let entry = planners::PlannerEntry::parse(&def_spec.planners["paper"], problem.max_iter())
        .unwrap_or_else(|e| panic!("{e}"));
    let settings: planners::PlannerSettings =
        planners::registry::deserialize_settings(&entry.settings).unwrap();
    let planner = planners::ShippedPlanner::new(
        planners::PlannerAlgorithm::from_name(&entry.algorithm).unwrap(),
        problem,
        &settings,
    )
    .unwrap();
    let terminal = Terminal::goal_ball(problem.goal_tol);
    let mut caches = std::collections::HashMap::new();
    let (mut runs, mut found, mut rated) = (0, 0, 0);
    let (mut min_ratio, mut sum_ratio) = (f64::INFINITY, 0.0);
    while found < successes {
        assert!(runs < 20 * successes, "too few successful runs");
        let seed = planners::trial_seed(experiment_seed, runs as u64);
        runs += 1;
        let x0 = starts(seed);
        let p = problem.with_start(x0);
        let result = planner.plan_from(&x0, seed, &entry.termination, &mut planners::NoObserver);
        let Some(best) = result.best else { continue };
        found += 1;
        let cache = caches
            .entry((x0[0].to_bits(), x0[1].to_bits()))
            .or_insert_with(|| QpCache::new(&p, terminal, QpOptions::default()));
        let qp = cache.get(best.steps).unwrap();
        // The tree's path is a feasible point of this QP, so the QP must be solvable.
        assert!(
            qp.status.is_solved(),
            "seed {seed}: N = {} {:?}",
            best.steps,
            qp.status
        );
        let j_qp = qp.cost.unwrap();
        assert!(
            best.cost >= j_qp - 1e-6,
            "seed {seed}: J_tree {} < J*_QP({}) = {j_qp}",
            best.cost,
            best.steps
        );
        // The ratio is meaningful away from J* = 0 (a start whose free motion ends in the ball:
        // the QP's J* is then 0 to solver precision and the tree may also pay 0).
        if j_qp > 1e-3 {
            let ratio = best.cost / j_qp;
            min_ratio = min_ratio.min(ratio);
            sum_ratio += ratio;
            rated += 1;
        }
    }
    (runs, min_ratio, sum_ratio / rated as f64)
}

#[test]
fn tree_cost_is_bounded_below_by_the_qp_at_its_own_horizon() {
    let p = paper_problem();
    let x0 = p.x0;
    let (runs, min_ratio, mean_ratio) = check_invariant(&p, 200, &mut |_| x0, 1);
    println!(
        "x0 = (0, 0): 200 successes in {runs} runs; J_tree / J*_QP(N): min {min_ratio:.3}, mean {mean_ratio:.3}"
    );
    assert!(min_ratio >= 1.0 - 1e-6);
}

#[test]
fn invariant_holds_from_random_starts() {
    let p = paper_problem();
    let (lo, hi) = (p.state_box.min, p.state_box.max);
    let goal = p.goal;
    let tol = p.goal_tol;
    let mut starts = |seed: u64| {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        loop {
            let x = nalgebra::Vector2::new(
                rng.random_range(lo[0]..hi[0]),
                rng.random_range(lo[1]..hi[1]),
            );
            if (x - goal).norm() > tol {
                return x;
            }
        }
    };
    let (runs, min_ratio, mean_ratio) = check_invariant(&p, 60, &mut starts, 2);
    println!(
        "random starts: 60 successes in {runs} runs; J_tree / J*_QP(N): min {min_ratio:.3}, mean {mean_ratio:.3}"
    );
    assert!(min_ratio >= 1.0 - 1e-6);
}
