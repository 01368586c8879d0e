//! Planner benchmarks: the paper's 1000-iteration plan per integrator and nearest index, and
//! growing a tree to 10^5 nodes (iterations per second printed).
//!
//! `cargo bench -p planners` (add `-- --quick` for a shorter run).

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ocp::spec::NearestKind;
use ocp::{IntegratorKind, Oscillator, Problem};
use planners::{NoObserver, PaperPlanner, PlannerConfig};

fn oscillator() -> Problem<2, 1, Oscillator> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
    let ocp::AnyProblem::Oscillator(p) = def.problem;
    p
}

fn integrators(file: IntegratorKind) -> [(&'static str, IntegratorKind); 3] {
    [
        ("dopri5", file),
        ("rk4", IntegratorKind::Rk4 { steps: 1 }),
        ("exact", IntegratorKind::Exact),
    ]
}

fn nearest_name(n: NearestKind) -> &'static str {
    match n {
        NearestKind::Linear => "linear",
        NearestKind::KdTree => "kd-tree",
    }
}

/// The paper's configuration (p = 0.5, max_iter = floor(100 / 0.1) = 1000) without stopping
/// at the first solution: all 1000 iterations.
fn paper_1000(c: &mut Criterion) {
    let base = oscillator();
    let mut group = c.benchmark_group("paper_1000_iterations");
    group.throughput(Throughput::Elements(1000));
    for (name, integrator) in integrators(base.integrator) {
        let problem = Problem {
            integrator,
            ..base.clone()
        };
        for nearest in [NearestKind::Linear, NearestKind::KdTree] {
            let config = PlannerConfig::paper(problem.max_iter()).with_nearest(nearest);
            let planner = PaperPlanner::new(&problem, &config).expect("valid");
            let mut seed = 0;
            group.bench_function(BenchmarkId::new(name, nearest_name(nearest)), |b| {
                b.iter(|| {
                    seed += 1;
                    black_box(planner.plan(seed % 64, &mut NoObserver))
                })
            });
        }
    }
    group.finish();
}

const NODES: usize = 100_000;
const GROWTH_SEED: u64 = 1;

fn growth_planner(
    integrator: IntegratorKind,
    nearest: NearestKind,
) -> PaperPlanner<2, 1, Oscillator> {
    let problem = Problem {
        integrator,
        ..oscillator()
    };
    let config = PlannerConfig {
        max_iter: 100 * NODES,
        max_nodes: Some(NODES),
        ..PlannerConfig::paper(0)
    }
    .with_nearest(nearest);
    PaperPlanner::new(&problem, &config).expect("valid")
}

/// Best-of-`runs` wall time of growing the tree, printed as iterations per second.
fn report_growth(label: &str, planner: &PaperPlanner<2, 1, Oscillator>, runs: usize) -> usize {
    let mut best = Duration::MAX;
    let mut iterations = 0;
    for _ in 0..runs {
        let t = Instant::now();
        let r = planner.plan(GROWTH_SEED, &mut NoObserver);
        best = best.min(t.elapsed());
        assert_eq!(r.tree.len(), NODES);
        iterations = r.iterations;
    }
    println!(
        "grow to {NODES} nodes, {label}: {iterations} iterations in {:.1} ms (best of {runs}) \
         = {:.3e} iterations/s",
        best.as_secs_f64() * 1e3,
        iterations as f64 / best.as_secs_f64()
    );
    iterations
}

/// Growing the tree to 10^5 nodes: exact and dopri5 with the k-d tree (criterion), and the
/// paper's linear scan timed by hand (a few runs: it is quadratic).
fn grow_1e5(c: &mut Criterion) {
    let file = oscillator().integrator;
    let mut group = c.benchmark_group("grow_to_1e5_nodes");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for (name, integrator) in [("exact", IntegratorKind::Exact), ("dopri5", file)] {
        let planner = growth_planner(integrator, NearestKind::KdTree);
        let iterations = report_growth(&format!("{name} + kd-tree"), &planner, 3);
        group.throughput(Throughput::Elements(iterations as u64));
        group.bench_function(BenchmarkId::new(name, "kd-tree"), |b| {
            b.iter(|| black_box(planner.plan(GROWTH_SEED, &mut NoObserver)))
        });
    }
    group.finish();
    report_growth(
        "exact + linear",
        &growth_planner(IntegratorKind::Exact, NearestKind::Linear),
        2,
    );
}

criterion_group!(benches, paper_1000, grow_1e5);
criterion_main!(benches);
