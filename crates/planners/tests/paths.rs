//! Invariants of the trees and paths the paper's planner returns.

mod common;

use common::{oscillator, oscillator_with, random_start};
use ocp::IntegratorKind;
use planners::{NoObserver, PaperPlanner, PlanResult, PlannerSettings, StopReason, Termination};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const TIGHT: IntegratorKind = IntegratorKind::Dopri5 {
    rtol: 1e-12,
    atol: 1e-12,
};

/// All 1000 iterations of the paper's budget.
fn full_run() -> Termination {
    Termination::iterations(1000)
}

/// The paper's planner at its defaults (p = 0.5, k-d tree).
fn paper(problem: &ocp::Problem<2, 1, ocp::Oscillator>) -> PaperPlanner<2, 1, ocp::Oscillator> {
    PaperPlanner::new(problem, &PlannerSettings::default()).unwrap()
}

/// Tree-wide invariants: parents earlier, depth = parent's + 1, s never decreases along an
/// edge, every node in the state box, every control within bounds, and each child is the
/// propagator's step from its parent under its control (bit for bit: same propagator).
fn check_tree(planner: &PaperPlanner<2, 1, ocp::Oscillator>, r: &PlanResult<2, 1>) {
    let p = planner.problem();
    let nodes = r.tree.nodes();
    assert!(nodes[0].is_root() && nodes[0].cost == 0.0 && nodes[0].depth == 0);
    for (i, n) in nodes.iter().enumerate().skip(1) {
        let j = n.parent().expect("only the root has no parent");
        assert!(j < i, "node {i} has parent {j}, not an earlier node");
        let parent = &nodes[j];
        assert_eq!(n.depth, parent.depth + 1);
        assert!(n.cost >= parent.cost, "s decreases on edge {j} -> {i}");
        assert!(p.state_box.contains(&n.x), "node {i} outside the state box");
        assert!(
            p.control_box.contains(&n.control),
            "control of node {i} out of bounds"
        );
        let (x, s) = planner
            .propagator()
            .step(&parent.x, parent.cost, &n.control)
            .expect("re-stepping an accepted edge succeeds");
        assert_eq!(
            (x, s),
            (n.x, n.cost),
            "node {i} is not the step from its parent"
        );
    }
    assert_eq!(
        r.tree.len() + r.rejected_out_of_bounds + r.rejected_integration,
        r.iterations + 1,
        "every iteration adds a node or is counted as rejected"
    );
}

/// Path invariants, and re-simulation of its controls from x0 with the exact zero-order hold
/// (independent of the tree's integrator) reproduces states and costs to `tol`.
fn check_best_path(planner: &PaperPlanner<2, 1, ocp::Oscillator>, r: &PlanResult<2, 1>, tol: f64) {
    let p = planner.problem();
    let best = r.best.as_ref().expect("solved");
    let n = best.steps;
    assert_eq!(best.states.len(), n + 1);
    assert_eq!(best.costs.len(), n + 1);
    assert_eq!(best.controls.len(), n);
    assert_eq!(best.states[0], r.tree.root().x);
    assert_eq!(best.costs[0], 0.0);
    assert_eq!(best.cost, best.costs[n]);
    assert_eq!(best.cost, r.tree.node(best.node).cost);
    assert!(
        best.costs.windows(2).all(|w| w[1] >= w[0]),
        "s decreases along the path"
    );
    assert!(
        p.goal_reached(&best.states[n]),
        "path ends outside the goal ball"
    );
    assert!(best.states.iter().all(|x| p.state_box.contains(x)));
    assert!(best.controls.iter().all(|u| p.control_box.contains(u)));
    // No cheaper goal node in the tree.
    let cheapest = r
        .tree
        .nodes()
        .iter()
        .filter(|m| p.goal_reached(&m.x))
        .map(|m| m.cost)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best.cost, cheapest);
    // Same propagator: bitwise.
    let again = planner
        .propagator()
        .rollout(&best.states[0], &best.controls)
        .unwrap();
    for (k, (x, s)) in again.iter().enumerate() {
        assert_eq!(
            (*x, *s),
            (best.states[k], best.costs[k]),
            "rollout step {k}"
        );
    }
    // The exact zero-order hold: within the integrator's error.
    let exact = p.propagator_with(IntegratorKind::Exact).unwrap();
    let z = exact.rollout(&best.states[0], &best.controls).unwrap();
    let worst = z
        .iter()
        .zip(best.states.iter().zip(&best.costs))
        .map(|((x, s), (bx, bs))| (x - bx).norm().max((s - bs).abs()))
        .fold(0.0, f64::max);
    eprintln!(
        "{} steps: largest deviation from the exact re-simulation {worst:.2e}",
        best.steps
    );
    for (k, (x, s)) in z.iter().enumerate() {
        assert!(
            (x - best.states[k]).norm() <= tol,
            "state {k}: {x} vs {}",
            best.states[k]
        );
        assert!(
            (s - best.costs[k]).abs() <= tol,
            "cost {k}: {s} vs {}",
            best.costs[k]
        );
    }
    // The analytic cost of piecewise-constant controls: J = dt/2 Σ u_k^2.
    let j: f64 = best.controls.iter().map(|u| 0.5 * u[0] * u[0] * p.dt).sum();
    assert!((j - best.cost).abs() <= tol, "J {j} vs {}", best.cost);
}

#[test]
fn tight_dopri5_paths_resimulate_within_1e9() {
    let problem = oscillator_with(TIGHT);
    let planner = paper(&problem);
    let mut solved = 0;
    for seed in 0..12 {
        let r = planner.plan(seed, &full_run(), &mut NoObserver);
        check_tree(&planner, &r);
        assert_eq!(r.stop_reason, StopReason::MaxIterations);
        assert_eq!(r.iterations, 1000);
        if r.best.is_some() {
            check_best_path(&planner, &r, 1e-9);
            solved += 1;
        }
    }
    assert!(solved >= 10, "only {solved} of 12 runs solved");
}

#[test]
fn exact_integrator_paths_from_random_starts() {
    let problem = oscillator_with(IntegratorKind::Exact);
    let planner = paper(&problem);
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut solved = 0;
    for seed in 0..100 {
        let x0 = random_start(&problem, &mut rng);
        let r = planner.plan_from(&x0, seed, &full_run(), &mut NoObserver);
        check_tree(&planner, &r);
        if r.best.is_some() {
            check_best_path(&planner, &r, 1e-12);
            solved += 1;
        }
    }
    assert!(solved >= 50, "only {solved} of 100 runs solved");
}

#[test]
fn stop_at_first_stops_at_the_first_solution() {
    let (problem, _) = oscillator();
    let planner = paper(&problem);
    let first_only = full_run().stop_at_first();
    for seed in 0..10 {
        let r = planner.plan(seed, &first_only, &mut NoObserver);
        let full = paper(&problem).plan(seed, &full_run(), &mut NoObserver);
        let first = full.first.expect("the full run solves");
        let best = r.best.as_ref().expect("solved");
        assert_eq!(r.stop_reason, StopReason::FirstSolution);
        assert_eq!(r.iterations, first.iteration);
        assert_eq!(best.iteration, first.iteration);
        assert_eq!((best.cost, best.steps), (first.cost, first.steps));
        assert_eq!(r.first, full.first);
        // The stopped tree is a prefix of the full one (same random stream).
        assert_eq!(r.tree.nodes(), &full.tree.nodes()[..r.tree.len()]);
        assert!(full.best_cost() <= first.cost);
    }
}

#[test]
fn max_nodes_stops_the_tree() {
    let problem = oscillator_with(IntegratorKind::Exact);
    let termination = Termination::iterations(1_000_000).with_max_nodes(5000);
    let r = paper(&problem).plan(3, &termination, &mut NoObserver);
    assert_eq!(r.tree.len(), 5000);
    assert_eq!(r.stop_reason, StopReason::MaxNodes);
}

#[test]
fn bad_configs_are_errors_not_panics() {
    let (problem, _) = oscillator();
    let with_p = |prob_contr| PlannerSettings {
        prob_contr,
        ..PlannerSettings::default()
    };
    assert!(matches!(
        PaperPlanner::new(&problem, &with_p(1.2)),
        Err(planners::PlanError::InvalidConfig {
            field: "prob_contr",
            ..
        })
    ));
    let mut narrow = problem.clone();
    narrow.control_box.min[0] = 0.2;
    narrow.control_box.max[0] = 0.7;
    // The key that sets the smallest p is named, with the bound that has no integer.
    match PaperPlanner::new(&narrow, &PlannerSettings::default()) {
        Err(planners::PlanError::InvalidConfig { field, reason }) => {
            assert_eq!(field, "prob_contr");
            assert!(reason.contains("[0.2, 0.7]"), "{reason}");
        }
        other => panic!("expected an error naming prob_contr, got {other:?}"),
    }
    let scheduled = PlannerSettings {
        schedule: Some(planners::ScheduleSettings {
            p_start: 0.3,
            p_end: 1.0,
            ramp_nodes: None,
        }),
        ..PlannerSettings::default()
    };
    assert!(matches!(
        PaperPlanner::new(&narrow, &scheduled),
        Err(planners::PlanError::InvalidConfig {
            field: "schedule.p_start",
            ..
        })
    ));
    // p = 1 needs no integer.
    assert!(PaperPlanner::new(&narrow, &with_p(1.0)).is_ok());
}

/// A wall-clock limit stops a run that its iteration and node budgets would not (the clock
/// is read every 64 iterations), with the run's tree as far as it got. (About 5 * 10^4
/// iterations fit in 20 ms; the node budget only caps what is reserved up front.)
#[test]
fn time_limit_stops_the_run() {
    let problem = oscillator_with(IntegratorKind::Exact);
    let termination = Termination::iterations(planners::executor::MAX_ITERATIONS)
        .with_max_nodes(500_000)
        .with_time_limit(std::time::Duration::from_millis(20));
    let started = std::time::Instant::now();
    let r = paper(&problem).plan(4, &termination, &mut NoObserver);
    assert_eq!(r.stop_reason, StopReason::TimeLimit);
    assert!(started.elapsed() < std::time::Duration::from_secs(10));
    assert!(
        r.iterations >= 64 && r.iterations % 64 == 63,
        "{}",
        r.iterations
    );
    assert_eq!(
        r.tree.len() + r.rejected_out_of_bounds + r.rejected_integration,
        r.iterations + 1
    );
}

/// A deadline from outside the run stops it like a time limit, as `Deadline` (unfinished);
/// a run whose deadline has already passed does not start: the root alone, 0 iterations.
#[test]
fn a_deadline_stops_or_skips_the_run() {
    let problem = oscillator_with(IntegratorKind::Exact);
    let base = Termination::iterations(planners::executor::MAX_ITERATIONS).with_max_nodes(500_000);
    let soon = std::time::Instant::now() + std::time::Duration::from_millis(20);
    let r = paper(&problem).plan(4, &base.with_deadline(soon), &mut NoObserver);
    assert_eq!(r.stop_reason, StopReason::Deadline);
    assert!(
        r.iterations >= 64 && r.iterations % 64 == 63,
        "{}",
        r.iterations
    );
    let past = std::time::Instant::now();
    let r = paper(&problem).plan(4, &base.with_deadline(past), &mut NoObserver);
    assert_eq!(r.stop_reason, StopReason::Deadline);
    assert_eq!((r.iterations, r.tree.len(), r.best.is_none()), (0, 1, true));
    assert_eq!(r.tree.nodes()[0].x, problem.x0);
    // Without a deadline the same run is untouched (the time limit's own test above).
    let r = paper(&problem).plan(4, &Termination::iterations(1000), &mut NoObserver);
    assert_eq!(r.stop_reason, StopReason::MaxIterations);
}
