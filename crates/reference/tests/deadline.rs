//! The process-wide deadline stops the best-horizon search and SCP with the best found as
//! not converged; cleared, the same calls solve again (own file: the deadline is global to
//! the test binary, so one test sets and clears it).

mod common;

use std::time::{Duration, Instant};

use nalgebra::{Vector1, Vector2};
use ocp::BoxBounds;
use reference::{
    HorizonSearch, QpOptions, ScpOptions, Status, Terminal, WarmStart, best_horizon_with, solve_scp,
};

#[test]
fn a_passed_deadline_stops_the_searches_and_clearing_it_restores_them() {
    // Active bounds: the search needs several QPs to prove its minimum.
    let mut p = common::oscillator(1.0, [1.5, 0.0], [-1.5, 0.0], 0.4, 0.1);
    p.state_box = BoxBounds::new(Vector2::new(-2.0, -1.2), Vector2::new(2.0, 2.0));
    p.control_box = BoxBounds::new(Vector1::new(-0.4), Vector1::new(0.4));
    let ball = Terminal::Ball { tol: 0.1 };
    let search = HorizonSearch::default();
    let full = best_horizon_with(&p, 60, ball, QpOptions::default(), search).unwrap();
    assert_eq!(full.status, Status::Solved);
    assert!(!full.checks.is_empty());
    let warm = WarmStart::Naive;
    let scp = solve_scp(&p, 35, ball, &warm, &ScpOptions::default()).unwrap();
    assert!(scp.iterations > 0);

    reference::deadline::set_deadline(Some(Instant::now()));
    assert!(reference::deadline::expired());
    let started = Instant::now();
    let cut = best_horizon_with(&p, 60, ball, QpOptions::default(), search).unwrap();
    assert_eq!(cut.status, Status::NotConverged);
    assert!(cut.checks.is_empty());
    // What it reports still brackets the minimum from below.
    assert!(cut.lower_bound.unwrap() <= full.cost.unwrap() * (1.0 + 1e-9));
    let cut = solve_scp(&p, 35, ball, &warm, &ScpOptions::default()).unwrap();
    assert_eq!((cut.status, cut.iterations), (Status::NotConverged, 0));
    assert!(started.elapsed() < Duration::from_secs(5));

    // A deadline far ahead changes nothing.
    reference::deadline::set_deadline(Some(Instant::now() + Duration::from_secs(3600)));
    assert!(!reference::deadline::expired());
    let again = best_horizon_with(&p, 60, ball, QpOptions::default(), search).unwrap();
    assert_eq!((again.status, again.cost), (full.status, full.cost));
    reference::deadline::set_deadline(None);
    let again = solve_scp(&p, 35, ball, &warm, &ScpOptions::default()).unwrap();
    assert_eq!(
        (again.status, again.iterations),
        (scp.status, scp.iterations)
    );
}
