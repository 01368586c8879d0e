//! Reference-solver benchmarks on the paper's oscillator (problems/oscillator.toml):
//! the QP with N = 1000 (T = 100, dt = 0.1), the Pontryagin closed form and shooting, and
//! the best-horizon search over N <= 1000; and sequential convex programming on the
//! oscillator (N = 18 from the naive start, where it reproduces the QP) and on a damped
//! pendulum swing-up defined here (nonlinear, rk4).
//!
//! `cargo bench -p reference` (add `-- --quick` for a shorter run).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SMatrix, SVector, Vector1, Vector2};
use ocp::{BoxBounds, IntegratorKind, Oscillator, Problem, RunningCost, System};
use reference::{
    PmpOptions, QpOptions, ScpOptions, Terminal, WarmStart, best_horizon, solve_pmp_with, solve_qp,
    solve_scp, unconstrained_costs,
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

/// theta'' = -(g/l) sin(theta) - b theta' + u (as in tests/scp.rs).
#[derive(Debug, Clone)]
struct BenchPendulum;

impl System<2, 1> for BenchPendulum {
    fn name(&self) -> &'static str {
        "bench-pendulum"
    }
    fn dynamics(&self, x: &SVector<f64, 2>, u: &SVector<f64, 1>) -> SVector<f64, 2> {
        Vector2::new(x[1], -9.81 * x[0].sin() - 0.1 * x[1] + u[0])
    }
    fn jacobians(
        &self,
        x: &SVector<f64, 2>,
        _u: &SVector<f64, 1>,
    ) -> Option<(SMatrix<f64, 2, 2>, SMatrix<f64, 2, 1>)> {
        Some((
            SMatrix::<f64, 2, 2>::new(0.0, 1.0, -9.81 * x[0].cos(), -0.1),
            SMatrix::<f64, 2, 1>::new(0.0, 1.0),
        ))
    }
    fn state_names(&self) -> [&'static str; 2] {
        ["theta", "omega"]
    }
}

/// Swing-up from rest to (pi, 0) within 0.1, |u| <= 4, 40 steps of 0.1 s, rk4 (2 sub-steps).
fn pendulum() -> Problem<2, 1, BenchPendulum> {
    Problem {
        system: BenchPendulum,
        cost: RunningCost::control_energy(),
        x0: Vector2::new(0.0, 0.0),
        goal: Vector2::new(std::f64::consts::PI, 0.0),
        goal_tol: 0.1,
        state_box: BoxBounds::new(
            Vector2::new(-2.0 * std::f64::consts::PI, -8.0),
            Vector2::new(2.0 * std::f64::consts::PI, 8.0),
        ),
        control_box: BoxBounds::new(Vector1::new(-4.0), Vector1::new(4.0)),
        dt: 0.1,
        t_max: 10.0,
        integrator: IntegratorKind::Rk4 { steps: 2 },
        obstacles: Default::default(),
    }
}

fn scp(c: &mut Criterion) {
    let p = oscillator();
    let ball = Terminal::goal_ball(p.goal_tol);
    let o = ScpOptions::default();
    let mut g = c.benchmark_group("scp");
    g.sample_size(20);
    for (name, terminal) in [
        ("oscillator N=18 ball naive", ball),
        ("oscillator N=18 exact naive", Terminal::Exact),
    ] {
        let sol =
            solve_scp(&p, 18, terminal, &WarmStart::Naive, &o).unwrap_or_else(|e| panic!("{e}"));
        println!(
            "scp {name}: {} J = {:.9}, {} SCP iterations, {} IP iterations, Clarabel {:.2} ms of {:.2} ms",
            sol.status,
            sol.cost,
            sol.iterations,
            sol.clarabel_iterations,
            sol.clarabel_time * 1e3,
            sol.solve_time * 1e3
        );
        g.bench_function(name, |b| {
            b.iter(|| solve_scp(black_box(&p), 18, terminal, &WarmStart::Naive, &o))
        });
    }
    let pend = pendulum();
    let pball = Terminal::goal_ball(pend.goal_tol);
    let sol = solve_scp(&pend, 40, pball, &WarmStart::Naive, &o).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "scp pendulum N=40 ball naive: {} J = {:.9}, {} SCP iterations ({} corrected, {} rejected), {} IP iterations, Clarabel {:.1} ms of {:.1} ms",
        sol.status,
        sol.cost,
        sol.iterations,
        sol.history.iter().filter(|s| s.corrected).count(),
        sol.history.iter().filter(|s| !s.accepted).count(),
        sol.clarabel_iterations,
        sol.clarabel_time * 1e3,
        sol.solve_time * 1e3
    );
    g.sample_size(10);
    g.bench_function("pendulum N=40 ball naive", |b| {
        b.iter(|| solve_scp(black_box(&pend), 40, pball, &WarmStart::Naive, &o))
    });
    // Polishing a feasible path: the exact-hit optimum, relaxed to the ball.
    let exact = solve_scp(&pend, 40, Terminal::Exact, &WarmStart::Naive, &o)
        .unwrap_or_else(|e| panic!("{e}"));
    let warm = WarmStart::Controls(exact.controls.clone());
    let sol = solve_scp(&pend, 40, pball, &warm, &o).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "scp pendulum N=40 ball from the exact-hit path: {} J = {:.9} (warm {:.9}), {} SCP iterations, {:.1} ms",
        sol.status,
        sol.cost,
        sol.warm_start_cost,
        sol.iterations,
        sol.solve_time * 1e3
    );
    g.bench_function("pendulum N=40 ball polish", |b| {
        b.iter(|| solve_scp(black_box(&pend), 40, pball, &warm, &o))
    });
    g.finish();
}

criterion_group!(benches, qp, pontryagin, horizon, scp);
criterion_main!(benches);
