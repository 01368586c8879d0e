//! Reference-solver benchmarks on the paper's oscillator (problems/oscillator.toml):
//! the QP with N = 1000 (T = 100, dt = 0.1), the Pontryagin closed form and shooting, and
//! the best-horizon search over N <= 1000.
//!
//! `cargo bench -p reference` (add `-- --quick` for a shorter run).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use ocp::{Oscillator, Problem};
use reference::{
    PmpOptions, QpOptions, Terminal, best_horizon, solve_pmp_with, solve_qp, unconstrained_costs,
};

fn oscillator() -> Problem<2, 1, Oscillator> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
    let ocp::AnyProblem::Oscillator(p) = def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    p
}

fn qp(c: &mut Criterion) {
    let p = oscillator();
    let ball = Terminal::goal_ball(p.goal_tol);
    let mut g = c.benchmark_group("qp");
    for (name, n, terminal, state_box) in [
        ("N=18 ball box", 18, ball, true),
        ("N=1000 exact box", 1000, Terminal::Exact, true),
        ("N=1000 ball box", 1000, ball, true),
        ("N=1000 ball no-box", 1000, ball, false),
    ] {
        let sol =
            solve_qp(&p, n, terminal, QpOptions { state_box }).unwrap_or_else(|e| panic!("{e}"));
        println!(
            "qp {name}: {:?} {:?}, J* = {:.9}, {} iterations, Clarabel solve_time {:.2} ms",
            sol.status,
            sol.formulation,
            sol.cost.unwrap_or(f64::NAN),
            sol.iterations,
            sol.solve_time * 1e3
        );
        g.bench_function(name, |b| {
            b.iter(|| solve_qp(black_box(&p), n, terminal, QpOptions { state_box }))
        });
    }
    // An active state box: from (1.5, 0) to (-1.5, 0) with x2 >= -1.2 (the free circle dips to
    // -1.5), so the screened condensed QP violates the box and the sparse QP runs as well.
    let mut boxed = p.clone();
    boxed.x0 = nalgebra::Vector2::new(1.5, 0.0);
    boxed.goal = nalgebra::Vector2::new(-1.5, 0.0);
    boxed.state_box.min[1] = -1.2;
    let sol = solve_qp(&boxed, 1000, ball, QpOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "qp N=1000 ball active box: {:?} {:?} ({} solves), J* = {:.9}, {} iterations, Clarabel solve_time {:.2} ms",
        sol.status,
        sol.formulation,
        sol.solves,
        sol.cost.unwrap_or(f64::NAN),
        sol.iterations,
        sol.solve_time * 1e3
    );
    g.bench_function("N=1000 ball active box (sparse)", |b| {
        b.iter(|| solve_qp(black_box(&boxed), 1000, ball, QpOptions::default()))
    });
    g.finish();
}

fn pontryagin(c: &mut Criterion) {
    let p = oscillator();
    let ball = Terminal::goal_ball(p.goal_tol);
    let core = PmpOptions {
        samples: 0,
        ..PmpOptions::default()
    };
    let dense = PmpOptions::default();
    // An active bound for shooting: |u| <= 1 over 1.8 s (the unbounded optimum peaks at 1.086).
    let mut bounded = p.clone();
    bounded.control_box.min[0] = -1.0;
    bounded.control_box.max[0] = 1.0;
    let mut g = c.benchmark_group("pontryagin");
    g.bench_function("closed form T=1.8 exact", |b| {
        b.iter(|| solve_pmp_with(black_box(&p), 1.8, Terminal::Exact, &core))
    });
    g.bench_function("closed form T=1.8 ball", |b| {
        b.iter(|| solve_pmp_with(black_box(&p), 1.8, ball, &core))
    });
    g.bench_function("closed form T=100 ball", |b| {
        b.iter(|| solve_pmp_with(black_box(&p), 100.0, ball, &core))
    });
    g.bench_function("closed form T=1.8 exact + 1001 samples", |b| {
        b.iter(|| solve_pmp_with(black_box(&p), 1.8, Terminal::Exact, &dense))
    });
    g.bench_function("shooting |u|<=1 T=1.8 exact", |b| {
        b.iter(|| solve_pmp_with(black_box(&bounded), 1.8, Terminal::Exact, &core))
    });
    g.finish();
}

fn horizon(c: &mut Criterion) {
    let p = oscillator();
    let ball = Terminal::goal_ball(p.goal_tol);
    let mut g = c.benchmark_group("horizon");
    g.sample_size(20);
    g.bench_function("lower bounds N=1..1000 ball", |b| {
        b.iter(|| unconstrained_costs(black_box(&p), 1000, ball))
    });
    g.bench_function("best horizon N<=1000 ball", |b| {
        b.iter(|| best_horizon(black_box(&p), 1000, ball, QpOptions::default()))
    });
    g.finish();
}

criterion_group!(benches, qp, pontryagin, horizon);
criterion_main!(benches);
