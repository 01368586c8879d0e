//! The best-horizon search against brute force (every N solved by the QP).

mod common;

use common::{oscillator, paper_problem};
use nalgebra::Vector2;
use ocp::{BoxBounds, Oscillator, Problem};
use reference::{
    QpCache, QpOptions, Status, Terminal, best_horizon, solve_qp, unconstrained_costs,
};

/// min over N = 1..=n_max of J*_QP(N) by solving every QP: (argmin, min).
fn brute_force(
    p: &Problem<2, 1, Oscillator>,
    n_max: usize,
    terminal: Terminal,
) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    let lower = unconstrained_costs(p, n_max, terminal).unwrap();
    for n in 1..=n_max {
        let sol = solve_qp(p, n, terminal, QpOptions::default()).unwrap();
        if let Some(j) = sol.cost {
            // The closed-form unconstrained optimum is a lower bound at every N.
            let l = lower[n - 1].expect("reachable without bounds if reachable with them");
            assert!(l <= j + 1e-8 * j.max(1.0), "N = {n}: L = {l} > J = {j}");
            if best.is_none_or(|(_, b)| j < b) {
                best = Some((n, j));
            }
        } else {
            assert!(sol.status.is_infeasible(), "N = {n}: {:?}", sol.status);
        }
    }
    best
}

#[test]
fn best_horizon_equals_brute_force_with_active_bounds() {
    // From (1.5, 0) to (-1.5, 0): the free motion gets there at T = π, so the optimum is
    // interior (N ≈ 31 of 60). A state box cutting the free circle (x2 >= -1.2) and a
    // control bound make the bounds active, so the search must solve QPs.
    let mut p = oscillator(1.0, [1.5, 0.0], [-1.5, 0.0], 0.4, 0.1);
    p.state_box = BoxBounds::new(Vector2::new(-2.0, -1.2), Vector2::new(2.0, 2.0));
    for terminal in [Terminal::Exact, Terminal::Ball { tol: 0.1 }] {
        let (n_bf, j_bf) = brute_force(&p, 60, terminal).unwrap();
        let bh = best_horizon(&p, 60, terminal, QpOptions::default()).unwrap();
        assert_eq!(bh.status, Status::Solved);
        let j = bh.cost.unwrap();
        assert!(
            (j - j_bf).abs() < 1e-8 * j_bf.max(1e-3),
            "{terminal:?}: {j} vs {j_bf}"
        );
        assert_eq!(bh.best_steps, Some(n_bf), "{terminal:?}");
        let sol = bh.solution.as_ref().unwrap();
        assert_eq!(sol.n_steps, n_bf);
        assert!(bh.checks.len() < 60, "no cheaper than brute force");
        println!(
            "{terminal:?}: best N = {n_bf}, J = {j:.9}, {} QPs instead of 60, bounds inactive at the optimum: {}",
            bh.checks.len(),
            bh.bounds_inactive
        );
    }
}

#[test]
fn paper_case_best_horizon() {
    let p = paper_problem();
    // Brute force up to 120 steps: the same minimum.
    for terminal in [Terminal::Exact, Terminal::goal_ball(p.goal_tol)] {
        let (n_bf, j_bf) = brute_force(&p, 120, terminal).unwrap();
        let bh = best_horizon(&p, 120, terminal, QpOptions::default()).unwrap();
        assert_eq!(bh.best_steps, Some(n_bf));
        assert!((bh.cost.unwrap() - j_bf).abs() < 1e-8 * j_bf);
    }
    // The paper's budget (1000 steps): J*(N) keeps falling (pumping the oscillator slowly is
    // cheaper), the bounds are inactive there, and one QP confirms the closed form.
    for terminal in [Terminal::Exact, Terminal::goal_ball(p.goal_tol)] {
        let bh = best_horizon(&p, p.max_iter(), terminal, QpOptions::default()).unwrap();
        assert_eq!(bh.status, Status::Solved);
        assert_eq!(bh.best_steps, Some(1000));
        assert!(bh.bounds_inactive);
        assert_eq!(bh.checks.len(), 1);
        let l = bh.lower_bounds[999].unwrap();
        let j = bh.cost.unwrap();
        assert!((j - l).abs() < 1e-8 * l, "{j} vs {l}");
        println!(
            "{terminal:?}: best N = 1000, J* = {j:.9} ({:.1} ms)",
            bh.wall_time * 1e3
        );
    }
}

#[test]
fn no_feasible_horizon_is_infeasible() {
    // |u| <= 1 from rest to (1, 0): needs T >= 2, i.e. N >= 20 at dt = 0.1.
    let p = oscillator(0.0, [0.0, 0.0], [1.0, 0.0], 1.0, 0.1);
    let bh = best_horizon(&p, 19, Terminal::Exact, QpOptions::default()).unwrap();
    assert_eq!(bh.status, Status::Infeasible);
    assert!(bh.best_steps.is_none() && bh.solution.is_none());
    let bh = best_horizon(&p, 25, Terminal::Exact, QpOptions::default()).unwrap();
    assert_eq!(bh.status, Status::Solved);
    assert_eq!(bh.best_steps, Some(25));
}

#[test]
fn cache_solves_each_horizon_once() {
    let p = paper_problem();
    let terminal = Terminal::goal_ball(p.goal_tol);
    let mut cache = QpCache::new(&p, terminal, QpOptions::default());
    let a = cache.get(18).unwrap().cost.unwrap();
    let b = cache.get(18).unwrap().cost.unwrap();
    assert_eq!(a, b);
    cache.get(25).unwrap();
    assert_eq!(cache.solutions().len(), 2);
    let direct = solve_qp(&p, 18, terminal, QpOptions::default()).unwrap();
    assert_eq!(direct.cost.unwrap(), a);
}

#[test]
fn budgeted_search_brackets_the_minimum_and_skips_confirming_qps() {
    use reference::{HorizonSearch, best_horizon_with};
    // Active bounds (as above): a budget of 1 QP cannot prove the minimum; what it reports
    // must bracket the true minimum: lower_bound <= min <= cost.
    let mut p = oscillator(1.0, [1.5, 0.0], [-1.5, 0.0], 0.4, 0.1);
    p.state_box = BoxBounds::new(Vector2::new(-2.0, -1.2), Vector2::new(2.0, 2.0));
    let ball = Terminal::Ball { tol: 0.1 };
    let full = best_horizon(&p, 60, ball, QpOptions::default()).unwrap();
    let min = full.cost.unwrap();
    let budget = HorizonSearch {
        max_qps: Some(1),
        confirm_inactive: false,
    };
    let cut = best_horizon_with(&p, 60, ball, QpOptions::default(), budget).unwrap();
    assert_eq!(cut.status, Status::NotConverged);
    assert_eq!(cut.checks.len(), 1);
    let lower = cut
        .lower_bound
        .expect("a lower bound when the budget runs out");
    assert!(lower <= min * (1.0 + 1e-9), "{lower} > {min}");
    if let Some(upper) = cut.cost {
        assert!(upper >= min * (1.0 - 1e-9), "{upper} < {min}");
    }
    // Inactive bounds (the paper's case): the closed form is accepted without a QP and
    // equals the QP-confirmed minimum.
    let paper = paper_problem();
    let confirmed =
        best_horizon(&paper, 1000, Terminal::goal_ball(0.1), QpOptions::default()).unwrap();
    let fast = best_horizon_with(
        &paper,
        1000,
        Terminal::goal_ball(0.1),
        QpOptions::default(),
        budget,
    )
    .unwrap();
    assert_eq!(fast.status, Status::Solved);
    assert!(fast.checks.is_empty() && fast.solution.is_none());
    assert_eq!(fast.best_steps, confirmed.best_steps);
    let (a, b) = (fast.cost.unwrap(), confirmed.cost.unwrap());
    assert!((a - b).abs() <= 1e-7 * b, "{a} vs {b}");
}

/// Sizes beyond `reference::MAX_STEPS` are refused before anything is allocated: a tiny dt
/// or a huge horizon is an error, not a `capacity overflow` panic or an out-of-memory abort.
#[test]
fn step_counts_beyond_the_limit_are_refused_before_allocating() {
    use reference::{MAX_STEPS, ReferenceError, Terminal};
    let def = ocp::load_problem(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml"),
    )
    .unwrap();
    let ocp::AnyProblem::Oscillator(p) = &def.problem else {
        panic!("oscillator")
    };
    let ball = Terminal::goal_ball(p.goal_tol);
    let too_many = |e: ReferenceError| match e {
        ReferenceError::TooManySteps { steps, max, limit } => {
            assert_eq!((max, limit), (MAX_STEPS, "MAX_STEPS"));
            steps
        }
        other => panic!("expected TooManySteps, got {other}"),
    };
    for n in [MAX_STEPS + 1, usize::MAX / 2, usize::MAX] {
        let opts = reference::QpOptions { state_box: true };
        let e = reference::solve_qp(p, n, ball, opts).expect_err("too many");
        assert_eq!(too_many(e), n as f64);
        let e = reference::best_horizon(p, n, ball, opts).expect_err("too many");
        assert_eq!(too_many(e), n as f64);
        let e = reference::unconstrained_costs(p, n, ball).expect_err("too many");
        assert_eq!(too_many(e), n as f64);
    }
    // SCP solves a subproblem of N steps per iteration: its limit is lower.
    for n in [reference::MAX_SCP_STEPS + 1, usize::MAX] {
        let e = reference::solve_scp(
            p,
            n,
            ball,
            &reference::WarmStart::Naive,
            &reference::ScpOptions::default(),
        )
        .expect_err("too many");
        assert!(
            matches!(e, ReferenceError::TooManySteps { steps, max: reference::MAX_SCP_STEPS, limit: "MAX_SCP_STEPS" } if steps == n as f64),
            "{e}"
        );
    }
    // Pontryagin: T / dt steps beyond the limit (1e7 s of dt = 0.1 is 1e8 steps).
    let e = reference::solve_pmp(p, 1e7, ball).expect_err("too long");
    assert_eq!(too_many(e), 1e8);
    // At the limit's scale the closed form still answers.
    let ok = reference::solve_pmp(p, 1000.0, Terminal::Exact).unwrap();
    assert!(ok.status.is_solved(), "{:?}", ok.status);
    let e = reference::check_steps(f64::NAN).expect_err("nan");
    assert!(e.to_string().contains("reference::MAX_STEPS"), "{e}");
    assert_eq!(reference::check_steps(MAX_STEPS as f64).unwrap(), MAX_STEPS);
}
