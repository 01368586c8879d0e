//! The anytime planners of problems/oscillator_u2.toml against the QP at each path's own N:
//! no improvement ever beats J*_QP(N) (the lower-bound invariant, for every point of the
//! anytime curve), and AO-RRT with the incumbent-horizon heuristic is within issue 5's
//! ratio at 10^4 iterations.

use std::path::PathBuf;

use ocp::AnyProblem;
use planners::{NoObserver, PlannerEntry, Registry};
use reference::{QpCache, QpOptions, Terminal};

fn ratios_at(name: &str, iterations: usize, seeds: u64) -> Vec<f64> {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator_u2.toml");
    let def = ocp::load_problem(&file).unwrap();
    let AnyProblem::Oscillator(p) = &def.problem else {
        panic!("oscillator_u2 is the oscillator")
    };
    let mut entry = PlannerEntry::parse(&def.spec.planners[name], p.max_iter()).unwrap();
    entry.termination.max_iter = iterations;
    let planner = Registry::shipped()
        .build(&entry, &def.problem)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .downcast::<2, 1>()
        .unwrap();
    let mut qp = QpCache::new(p, Terminal::goal_ball(p.goal_tol), QpOptions::default());
    let mut last = Vec::new();
    for k in 0..seeds {
        let r = planner.plan_dyn(
            &p.x0,
            planners::trial_seed(1, k),
            &entry.termination,
            &mut NoObserver,
        );
        for h in &r.history {
            let j = qp
                .get(h.steps)
                .unwrap()
                .cost
                .expect("the path is feasible for the QP");
            assert!(
                h.cost >= j * (1.0 - 1e-9),
                "{name} seed {k}: J = {} below J*_QP({}) = {j}",
                h.cost,
                h.steps
            );
        }
        if let Some(h) = r.history.last() {
            last.push(h.cost / qp.get(h.steps).unwrap().cost.unwrap());
        }
    }
    last.sort_by(f64::total_cmp);
    last
}

/// The trials of `compare oscillator_u2` (seed 1), cut at 10^4 iterations: median 1.029 over
/// 30 seeds in crates/reference/examples/anytime_gap.rs; issue 5 asks for at most 1.05.
#[test]
fn incumbent_horizon_ao_rrt_is_within_five_percent_at_ten_thousand_iterations() {
    let r = ratios_at("ao-rrt-ih", 10_000, 6);
    eprintln!("ao-rrt-ih ratios at 1e4: {r:?}");
    assert_eq!(r.len(), 6, "every seed solved");
    let median = 0.5 * (r[2] + r[3]);
    assert!(median <= 1.05, "median ratio {median}");
}

/// The same invariant for the planners with a steered tail and without the heuristic.
#[test]
fn no_improvement_beats_the_qp_at_its_own_horizon() {
    for name in ["ao-rrt", "sst", "sst-connect"] {
        let r = ratios_at(name, 5_000, 4);
        assert!(r.iter().all(|&x| x >= 1.0 - 1e-9), "{name}: {r:?}");
    }
}
