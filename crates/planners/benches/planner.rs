//! Planner benchmarks: the paper's 1000-iteration plan per integrator and nearest index,
//! growing a tree to 10^5 nodes (iterations per second printed), and the anytime planners
//! (ao-rrt, sst, free and fixed horizon) at 10^3, 10^4 and 10^5 iterations
//! (`cargo bench -p planners --bench planner -- anytime`).
//!
//! `cargo bench -p planners` (add `-- --quick` for a shorter run).

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ocp::spec::NearestKind;
use ocp::{IntegratorKind, Oscillator, Problem};
use planners::{NoObserver, PaperPlanner, Planner, PlannerConfig};

fn oscillator() -> Problem<2, 1, Oscillator> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
    let ocp::AnyProblem::Oscillator(p) = def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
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
            report_paper(&format!("{name} + {}", nearest_name(nearest)), &planner, 5);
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

/// Time this thread has spent on a CPU (Linux: /proc/thread-self/schedstat), so figures
/// taken on a busy machine are not inflated by waiting for a core.
fn cpu_time() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(Duration::from_nanos(
        s.split_whitespace().next()?.parse().ok()?,
    ))
}

/// Best-of-`runs` wall and on-CPU time of `f`.
fn best_of(runs: usize, mut f: impl FnMut()) -> (Duration, Option<Duration>) {
    let (mut wall, mut cpu) = (Duration::MAX, None::<Duration>);
    for _ in 0..runs {
        let (t, c) = (Instant::now(), cpu_time());
        f();
        wall = wall.min(t.elapsed());
        if let (Some(c0), Some(c1)) = (c, cpu_time()) {
            cpu = Some(cpu.map_or(c1 - c0, |b| b.min(c1 - c0)));
        }
    }
    (wall, cpu)
}

fn per_second(n: usize, d: Option<Duration>) -> String {
    d.map_or("n/a".into(), |d| {
        format!("{:.3e}", n as f64 / d.as_secs_f64())
    })
}

/// Growing the tree, printed as iterations per second (wall and on-CPU).
fn report_growth(label: &str, planner: &PaperPlanner<2, 1, Oscillator>, runs: usize) -> usize {
    let r = planner.plan(GROWTH_SEED, &mut NoObserver);
    assert_eq!(r.tree.len(), NODES);
    let iterations = r.iterations;
    let (wall, cpu) = best_of(runs, || {
        black_box(planner.plan(GROWTH_SEED, &mut NoObserver));
    });
    println!(
        "grow to {NODES} nodes, {label}: {iterations} iterations, best of {runs}: wall {:.1} ms \
         = {} it/s; on-CPU {:.1} ms = {} it/s",
        wall.as_secs_f64() * 1e3,
        per_second(iterations, Some(wall)),
        cpu.map_or(f64::NAN, |c| c.as_secs_f64() * 1e3),
        per_second(iterations, cpu),
    );
    iterations
}

/// The 1000-iteration plan timed by hand: mean over 64 seeds, best of `runs` rounds.
fn report_paper(label: &str, planner: &PaperPlanner<2, 1, Oscillator>, runs: usize) {
    let (wall, cpu) = best_of(runs, || {
        for seed in 0..64 {
            black_box(planner.plan(seed, &mut NoObserver));
        }
    });
    println!(
        "paper 1000 iterations, {label}: wall {:.1} us per plan; on-CPU {:.1} us per plan",
        wall.as_secs_f64() * 1e6 / 64.0,
        cpu.map_or(f64::NAN, |c| c.as_secs_f64() * 1e6 / 64.0),
    );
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
        1,
    );
}

/// The anytime planners on the oscillator with u in [-2, 2] and the exact integrator (the
/// tuning problem of crates/reference/examples/anytime_gap.rs), with the parameter sets of
/// BENCHMARKS.md, at 10^3, 10^4 and 10^5 iterations (seed 1).
fn anytime_planners(c: &mut Criterion) {
    let mut problem = Problem {
        integrator: IntegratorKind::Exact,
        ..oscillator()
    };
    problem.control_box.min[0] = -2.0;
    problem.control_box.max[0] = 2.0;
    let ao = |n| {
        let mut c = PlannerConfig {
            schedule: planners::ProbSchedule::Constant(1.0),
            controls_per_extension: 4,
            ..PlannerConfig::ao_rrt(n)
        };
        c.ao_rrt.cost_weight = 3.0;
        c
    };
    let sst = |n| {
        let mut c = PlannerConfig {
            schedule: planners::ProbSchedule::Constant(1.0),
            controls_per_extension: 4,
            goal_bias: 0.1,
            ..PlannerConfig::sst(n)
        };
        c.sst.selection_radius = 0.3;
        c.sst.pruning_radius = 0.05;
        c
    };
    let fixed = |c: PlannerConfig| PlannerConfig {
        fixed_horizon: Some(1.8),
        time_weight: 20.0,
        goal_bias: 0.1,
        ..c
    };
    let configs = [
        ("paper", PlannerConfig::paper(1)),
        ("ao-rrt", ao(1)),
        (
            "ao-rrt-ih",
            PlannerConfig {
                heuristic: planners::RankingHeuristic::IncumbentHorizon,
                ..ao(1)
            },
        ),
        ("sst", sst(1)),
        (
            "sst-connect",
            PlannerConfig {
                goal_connection: 8,
                ..sst(1)
            },
        ),
        ("ao-rrt-T18", fixed(ao(1))),
        ("sst-T18", fixed(sst(1))),
    ];
    for iterations in [1_000, 10_000, 100_000] {
        let mut group = c.benchmark_group(format!("anytime_{iterations}_iterations"));
        group.throughput(Throughput::Elements(iterations as u64));
        match iterations {
            1_000 => group
                .sample_size(50)
                .measurement_time(Duration::from_secs(2)),
            10_000 => group
                .sample_size(20)
                .measurement_time(Duration::from_secs(4)),
            _ => group
                .sample_size(10)
                .measurement_time(Duration::from_secs(10)),
        };
        for (name, config) in &configs {
            let config = PlannerConfig {
                max_iter: iterations,
                ..*config
            };
            let planner = Planner::new(&problem, &config).expect("valid");
            let r = planner.plan(1, &mut NoObserver);
            println!(
                "{name}, {iterations} iterations: {} nodes, best J {:.4} ({} steps), {} pruned",
                r.tree.len(),
                r.best_cost(),
                r.best.as_ref().map_or(0, |b| b.steps),
                r.pruned
            );
            group.bench_function(BenchmarkId::new(*name, iterations), |b| {
                b.iter(|| black_box(planner.plan(1, &mut NoObserver)))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, paper_1000, grow_1e5, anytime_planners);
criterion_main!(benches);
