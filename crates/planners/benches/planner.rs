//! Planner benchmarks: the paper's 1000-iteration plan per integrator and nearest index,
//! growing a tree to 10^5 nodes (iterations per second printed), the paper's planner at 10^6
//! iterations on one core (`cargo bench -p planners --bench planner -- paper_1e6`), and the
//! anytime planners (ao-rrt, sst, free and fixed horizon) at 10^3, 10^4 and 10^5 iterations
//! (`cargo bench -p planners --bench planner -- anytime`), and the paper's planner on
//! expression systems against the built-in ones (`-- expression_vs_builtin`), and the paper's
//! planner with ten obstacles against none (`-- obstacles`), and the kinodynamic planners
//! beside ao-rrt and sst among a wall and in the forest (`-- kinodynamic`).
//!
//! Every row names its integrator and sets it on the problem (the problem file's integrator
//! is `exact`; the `dopri5` rows run dopri5 at rtol 1e-8, atol 1e-10).
//!
//! `cargo bench -p planners` (add `-- --quick` for a shorter run).

#[path = "support/cpu_time.rs"]
mod cpu_time;

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use cpu_time::cpu_time;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use ocp::{IntegratorKind, Oscillator, Problem, System};
use planners::{
    AoRrtParams, NearestKind, NoObserver, PaperPlanner, PlannerAlgorithm, PlannerSettings,
    RankingHeuristic, ShippedPlanner, SstParams, Termination,
};

/// dopri5 as the problem files used to state it (rtol 1e-8, atol 1e-10).
const DOPRI5: IntegratorKind = IntegratorKind::Dopri5 {
    rtol: 1e-8,
    atol: 1e-10,
};

fn oscillator() -> Problem<2, 1, Oscillator> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
    let ocp::AnyProblem::Oscillator(p) = def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    p
}

/// The paper's problem with `integrator`.
fn oscillator_with(integrator: IntegratorKind) -> Problem<2, 1, Oscillator> {
    Problem {
        integrator,
        ..oscillator()
    }
}

fn integrators() -> [(&'static str, IntegratorKind); 3] {
    [
        ("dopri5", DOPRI5),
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
    let mut group = c.benchmark_group("paper_1000_iterations");
    group.throughput(Throughput::Elements(1000));
    for (name, integrator) in integrators() {
        let problem = oscillator_with(integrator);
        let termination = Termination::iterations(problem.max_iter());
        for nearest in [NearestKind::Linear, NearestKind::KdTree] {
            let settings = PlannerSettings::default().with_nearest(nearest);
            let planner = PaperPlanner::new(&problem, &settings).expect("valid");
            assert_eq!(planner.problem().integrator, integrator);
            report_paper(
                &format!("{name} + {}", nearest_name(nearest)),
                &planner,
                &termination,
                5,
            );
            let mut seed = 0;
            group.bench_function(BenchmarkId::new(name, nearest_name(nearest)), |b| {
                b.iter(|| {
                    seed += 1;
                    black_box(planner.plan(seed % 64, &termination, &mut NoObserver))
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
    let settings = PlannerSettings::default().with_nearest(nearest);
    PaperPlanner::new(&oscillator_with(integrator), &settings).expect("valid")
}

/// Until the tree has [`NODES`] nodes (the iteration budget is never reached).
fn growth() -> Termination {
    Termination::iterations(100 * NODES).with_max_nodes(NODES)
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
    let r = planner.plan(GROWTH_SEED, &growth(), &mut NoObserver);
    assert_eq!(r.tree.len(), NODES);
    let iterations = r.iterations;
    let (wall, cpu) = best_of(runs, || {
        black_box(planner.plan(GROWTH_SEED, &growth(), &mut NoObserver));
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
fn report_paper<const NX: usize, const NU: usize, S: System<NX, NU>>(
    label: &str,
    planner: &PaperPlanner<NX, NU, S>,
    termination: &Termination,
    runs: usize,
) {
    let (wall, cpu) = best_of(runs, || {
        for seed in 0..64 {
            black_box(planner.plan(seed, termination, &mut NoObserver));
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
    let mut group = c.benchmark_group("grow_to_1e5_nodes");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for (name, integrator) in [("exact", IntegratorKind::Exact), ("dopri5", DOPRI5)] {
        let planner = growth_planner(integrator, NearestKind::KdTree);
        assert_eq!(planner.problem().integrator, integrator);
        let iterations = report_growth(&format!("{name} + kd-tree"), &planner, 3);
        group.throughput(Throughput::Elements(iterations as u64));
        group.bench_function(BenchmarkId::new(name, "kd-tree"), |b| {
            b.iter(|| black_box(planner.plan(GROWTH_SEED, &growth(), &mut NoObserver)))
        });
    }
    group.finish();
    report_growth(
        "exact + linear",
        &growth_planner(IntegratorKind::Exact, NearestKind::Linear),
        1,
    );
}

/// Iterations of the long paper run (issue 11: under 1 s on one core is the goal).
const LONG_RUN: usize = 1_000_000;

/// The paper's planner (p = 0.5, k-d tree, `exact` step) on problems/oscillator.toml for all
/// 10^6 iterations (no stop at the first solution), one run on one thread: criterion in flat
/// sampling (10 runs), and the best of 3 timed by hand, wall and on-CPU.
fn paper_1e6(c: &mut Criterion) {
    let problem = oscillator_with(IntegratorKind::Exact);
    let planner = PaperPlanner::new(&problem, &PlannerSettings::default()).expect("valid");
    let termination = Termination::iterations(LONG_RUN);
    let r = planner.plan(GROWTH_SEED, &termination, &mut NoObserver);
    assert_eq!(r.iterations, LONG_RUN);
    let (wall, cpu) = best_of(3, || {
        black_box(planner.plan(GROWTH_SEED, &termination, &mut NoObserver));
    });
    println!(
        "paper {LONG_RUN} iterations, exact + kd-tree: {} nodes, best J {:.4}; best of 3: wall \
         {:.3} s = {} it/s; on-CPU {:.3} s = {} it/s",
        r.tree.len(),
        r.best_cost(),
        wall.as_secs_f64(),
        per_second(LONG_RUN, Some(wall)),
        cpu.map_or(f64::NAN, |c| c.as_secs_f64()),
        per_second(LONG_RUN, cpu),
    );
    let mut group = c.benchmark_group("paper_1e6_iterations");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .measurement_time(Duration::from_secs(15))
        .throughput(Throughput::Elements(LONG_RUN as u64));
    group.bench_function(BenchmarkId::new("exact", "kd-tree"), |b| {
        b.iter(|| black_box(planner.plan(GROWTH_SEED, &termination, &mut NoObserver)))
    });
    group.finish();
}

/// The anytime planners on the oscillator with u in [-2, 2] and the exact integrator (the
/// tuning problem of crates/reference/examples/anytime_gap.rs), with the parameter sets of
/// BENCHMARKS.md, at 10^3, 10^4 and 10^5 iterations (seed 1).
fn anytime_planners(c: &mut Criterion) {
    use PlannerAlgorithm::{AoRrt, Paper, Sst};
    let mut problem = oscillator_with(IntegratorKind::Exact);
    problem.control_box.min[0] = -2.0;
    problem.control_box.max[0] = 2.0;
    let ao = PlannerSettings {
        prob_contr: 1.0,
        controls_per_extension: 4,
        ao_rrt: Some(AoRrtParams {
            cost_weight: 3.0,
            ..AoRrtParams::default()
        }),
        ..PlannerSettings::default()
    };
    let sst = PlannerSettings {
        prob_contr: 1.0,
        controls_per_extension: 4,
        goal_bias: 0.1,
        sst: Some(SstParams {
            selection_radius: 0.3,
            pruning_radius: 0.05,
            ..SstParams::default()
        }),
        ..PlannerSettings::default()
    };
    let fixed = |s: PlannerSettings| PlannerSettings {
        fixed_horizon: Some(1.8),
        time_weight: Some(20.0),
        goal_bias: 0.1,
        ..s
    };
    let configs = [
        ("paper", Paper, PlannerSettings::default()),
        ("ao-rrt", AoRrt, ao),
        (
            "ao-rrt-ih",
            AoRrt,
            PlannerSettings {
                heuristic: RankingHeuristic::IncumbentHorizon,
                ..ao
            },
        ),
        ("sst", Sst, sst),
        (
            "sst-connect",
            Sst,
            PlannerSettings {
                goal_connection: Some(8),
                ..sst
            },
        ),
        ("ao-rrt-T18", AoRrt, fixed(ao)),
        ("sst-T18", Sst, fixed(sst)),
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
        let termination = Termination::iterations(iterations);
        for (name, algorithm, settings) in &configs {
            let planner = ShippedPlanner::new(*algorithm, &problem, settings).expect("valid");
            let r = planner.plan(1, &termination, &mut NoObserver);
            println!(
                "{name}, {iterations} iterations: {} nodes, best J {:.4} ({} steps), {} pruned",
                r.tree.len(),
                r.best_cost(),
                r.best.as_ref().map_or(0, |b| b.steps),
                r.pruned
            );
            group.bench_function(BenchmarkId::new(*name, "exact"), |b| {
                b.iter(|| black_box(planner.plan(1, &termination, &mut NoObserver)))
            });
        }
        group.finish();
    }
}

/// `file` with its `[system]` table replaced by `system` (an expression system).
fn with_expression_system(file: &str, system: &str) -> ocp::AnyProblem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems")
        .join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text.find("[system]").unwrap();
    let end = start + text[start..].find("\n[problem]").unwrap();
    let text = format!("{}{system}{}", &text[..start], &text[end..]);
    ocp::parse_problem(&path, &text)
        .unwrap_or_else(|e| panic!("{e}"))
        .problem
}

/// 1000 iterations of the paper's planner (kd-tree, rk4) on a built-in system and on the
/// same system written as an expression (`kind = "expression"`): the cost of evaluating the
/// dynamics from the problem file (target: at most 3x the built-in's iteration).
fn expression_systems(c: &mut Criterion) {
    let mut group = c.benchmark_group("expression_vs_builtin_1000_iterations");
    group.throughput(Throughput::Elements(1000));
    let rk4 = IntegratorKind::Rk4 { steps: 1 };
    let oscillator_expr = with_expression_system(
        "oscillator.toml",
        "[system]\nkind = \"expression\"\nstates = [\"x1\", \"x2\"]\ncontrols = [\"u\"]\n\
         parameters = { omega = 1.0 }\ndynamics = [\"x2\", \"-omega^2 * x1 + u\"]\n",
    );
    let pendulum_expr = with_expression_system(
        "pendulum.toml",
        "[system]\nkind = \"expression\"\nstates = [\"theta\", \"omega\"]\ncontrols = [\"u\"]\n\
         parameters = { g = 9.81, l = 1.0, b = 0.1 }\n\
         dynamics = [\"omega\", \"-g / l * sin(theta) - b * omega + u\"]\n",
    );
    let pendulum_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/pendulum.toml");
    let pendulum = ocp::load_problem(&pendulum_path).unwrap().problem;
    let oscillator = ocp::AnyProblem::Oscillator(oscillator_with(rk4));
    let termination = Termination::iterations(1000);
    let settings = PlannerSettings::default().with_nearest(NearestKind::KdTree);
    for (name, any) in [
        ("oscillator/built-in", oscillator),
        ("oscillator/expression", oscillator_expr),
        ("pendulum/built-in", pendulum),
        ("pendulum/expression", pendulum_expr),
    ] {
        ocp::with_problem!(&any, p => {
            let problem = Problem { integrator: rk4, ..p.clone() };
            let planner = PaperPlanner::new(&problem, &settings).expect("valid");
            report_paper(&format!("{name} + rk4 + kd-tree"), &planner, &termination, 5);
            let mut seed = 0;
            group.bench_function(BenchmarkId::new(name, "rk4"), |b| {
                b.iter(|| {
                    seed += 1;
                    black_box(planner.plan(seed % 64, &termination, &mut NoObserver))
                })
            });
        });
    }
    group.finish();
}

/// Iterations of the obstacle rows.
const OBSTACLE_ITERATIONS: usize = 10_000;

/// Ten boxes in the plane (x, v), about 10% of the state box [-2, 2]^2: the wall of issue 21
/// between the start and the goal and nine 0.4 x 0.4 boxes spread around it.
fn ten_boxes() -> ocp::Obstacles {
    let corners = [
        ([-0.1, 0.3], [0.4, 0.6]),
        ([-1.5, -1.5], [-1.1, -1.1]),
        ([-1.5, 0.5], [-1.1, 0.9]),
        ([-0.7, -1.0], [-0.3, -0.6]),
        ([0.6, -1.6], [1.0, -1.2]),
        ([1.3, -0.6], [1.7, -0.2]),
        ([1.3, 1.4], [1.7, 1.8]),
        ([-0.8, 1.3], [-0.4, 1.7]),
        ([0.3, 1.5], [0.7, 1.9]),
        ([-1.9, -0.4], [-1.5, 0.0]),
    ];
    let list = corners
        .iter()
        .enumerate()
        .map(|(k, &(min, max))| ocp::Obstacle {
            name: format!("box{k}"),
            axes: [0, 1],
            shape: ocp::Shape::Box { min, max },
        })
        .collect();
    ocp::Obstacles::new(list, 4)
}

/// The paper's planner (p = 0.5, k-d tree, `exact` step) for 10^4 iterations on the
/// oscillator with [`ten_boxes`] checked at 4 instants per step, against the same problem
/// without obstacles (issue 21's target: at most 2x the obstacle-free iteration time). The
/// hand-timed ratio (16 seeds, best of 5; wall and on-CPU) is printed.
fn obstacles(c: &mut Criterion) {
    let mut group = c.benchmark_group("obstacles_1e4_iterations");
    group.throughput(Throughput::Elements(OBSTACLE_ITERATIONS as u64));
    let termination = Termination::iterations(OBSTACLE_ITERATIONS);
    let boxed = Problem {
        obstacles: ten_boxes(),
        ..oscillator_with(IntegratorKind::Exact)
    };
    let settings = PlannerSettings::default();
    let rows = [
        ("free", boxed.without_obstacles()),
        ("ten-boxes-4-checks", boxed),
    ];
    let mut times = Vec::new();
    for (name, problem) in &rows {
        let planner = PaperPlanner::new(problem, &settings).expect("valid");
        let r = planner.plan(1, &termination, &mut NoObserver);
        let (wall, cpu) = best_of(5, || {
            for seed in 0..16 {
                black_box(planner.plan(seed, &termination, &mut NoObserver));
            }
        });
        let per_iteration = |d: Duration| d.as_secs_f64() / (16 * OBSTACLE_ITERATIONS) as f64;
        let (wall, cpu) = (per_iteration(wall), cpu.map(per_iteration));
        times.push((wall, cpu));
        println!(
            "obstacles, {name}: {} nodes, {} rejected for collisions, best J {:.4}; wall {:.1} ns, \
             on-CPU {:.1} ns per iteration",
            r.tree.len(),
            r.rejected_collision,
            r.best_cost(),
            wall * 1e9,
            cpu.map_or(f64::NAN, |c| c * 1e9)
        );
        let mut seed = 0;
        group.bench_function(BenchmarkId::new(*name, "exact + kd-tree"), |b| {
            b.iter(|| {
                seed += 1;
                black_box(planner.plan(seed % 16, &termination, &mut NoObserver))
            })
        });
    }
    group.finish();
    let cpu_ratio = match (times[1].1, times[0].1) {
        (Some(a), Some(b)) => a / b,
        _ => f64::NAN,
    };
    println!(
        "obstacles: ten boxes at 4 checks per step take {:.2}x (wall) / {cpu_ratio:.2}x (on-CPU) \
         the obstacle-free iteration time (target <= 2x)",
        times[1].0 / times[0].0,
    );
}

/// The kinodynamic planners beside ao-rrt and sst among obstacles, each with its file's
/// table, at the same cap of 10^4 iterations (`cargo bench -p planners --bench planner --
/// kinodynamic`): problems/oscillator_obstacle.toml (the wall, 4 checks per step) and
/// problems/double_integrator_2d_forest.toml (five rectangles, 8 checks per step).
/// krrt-star's iterations are mostly informed rejections once it has a path; kfmt-star's are
/// the expansions and draws of its batches (it stops when the last wave is exhausted, before
/// the cap).
fn kinodynamic(c: &mut Criterion) {
    kinodynamic_scene(
        c,
        "oscillator_obstacle.toml",
        "kinodynamic_obstacle_10000_iterations",
    );
    kinodynamic_scene(
        c,
        "double_integrator_2d_forest.toml",
        "kinodynamic_forest_10000_iterations",
    );
}

/// One criterion group: the four planners of `file`'s tables on its problem, seed 1.
fn kinodynamic_scene(c: &mut Criterion, file: &str, group_name: &str) {
    use PlannerAlgorithm::{AoRrt, KfmtStar, KrrtStar, Sst};
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems")
        .join(file);
    let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
    let table = |name: &str| -> PlannerSettings {
        let entry = planners::PlannerEntry::parse(&def.spec.planners[name], 1).unwrap();
        planners::registry::deserialize_settings(&entry.settings).unwrap()
    };
    let configs = [
        ("krrt-star", KrrtStar, table("krrt-star")),
        ("kfmt-star", KfmtStar, table("kfmt-star")),
        ("ao-rrt", AoRrt, table("ao-rrt")),
        ("sst", Sst, table("sst")),
    ];
    let termination = Termination::iterations(10_000);
    let mut group = c.benchmark_group(group_name);
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    ocp::with_problem!(&def.problem, problem => {
        for (name, algorithm, settings) in &configs {
            let planner = ShippedPlanner::new(*algorithm, problem, settings).expect("valid");
            let r = planner.plan(1, &termination, &mut NoObserver);
            println!(
                "{file} {name}: {} iterations, {} nodes, best J {:.4} ({} steps), {} pruned, \
                 {} collisions",
                r.iterations,
                r.tree.len(),
                r.best_cost(),
                r.best.as_ref().map_or(0, |b| b.steps),
                r.pruned,
                r.rejected_collision
            );
            group.throughput(Throughput::Elements(r.iterations as u64));
            group.bench_function(BenchmarkId::new(*name, "exact"), |b| {
                b.iter(|| black_box(planner.plan(1, &termination, &mut NoObserver)))
            });
        }
    });
    group.finish();
}

criterion_group!(
    benches,
    paper_1000,
    grow_1e5,
    paper_1e6,
    anytime_planners,
    expression_systems,
    obstacles,
    kinodynamic
);
criterion_main!(benches);
