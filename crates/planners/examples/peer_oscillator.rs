//! The project's side of the OMPL comparison (`bench/ompl/run.sh`): the paper's planner (as
//! OMPL's control::RRT: uniform continuous controls, no goal bias, one step of dt per
//! extension) or SST (one control per iteration, selection radius 0.2, pruning radius 0.1,
//! OMPL's defaults; no goal bias) on `problems/oscillator.toml`, for exactly ITERATIONS
//! iterations (no stop at the first solution), one thread:
//!
//! `cargo run --release -p planners --example peer_oscillator -- rrt|sst exact|rk4 ITERATIONS REPEATS`
//!
//! `exact` is the closed-form zero-order-hold step, `rk4` one RK4 step of dt, `wall` the exact
//! step among the obstacle of `problems/oscillator_obstacle.toml` at its 4 checked instants
//! per step (as bench/ompl/oscillator.cpp's `wall`). Prints the same
//! key=value line as bench/ompl/oscillator.cpp: best and median per-run wall and on-CPU
//! (`CLOCK_THREAD_CPUTIME_ID`) times over REPEATS runs (seeds 1..=REPEATS), and the nodes
//! and best cost of the last run.

#[path = "../benches/support/cpu_time.rs"]
mod cpu_time;

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use cpu_time::cpu_time;

use ocp::{IntegratorKind, Oscillator, Problem};
use planners::{
    NoObserver, PlannerAlgorithm, PlannerSettings, ShippedPlanner, SstParams, Termination,
};

const USAGE: &str = "usage: peer_oscillator rrt|sst exact|rk4|wall ITERATIONS REPEATS";

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn minimum(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn load_oscillator(name: &str) -> Result<Problem<2, 1, Oscillator>, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../problems/{name}.toml"));
    let def = ocp::load_problem(&path).map_err(|e| e.to_string())?;
    let ocp::AnyProblem::Oscillator(p) = def.problem else {
        return Err(format!("{} is not an oscillator problem", path.display()));
    };
    Ok(p)
}

/// problems/oscillator.toml with `integrator`, and with oscillator_obstacle.toml's obstacles
/// (and their checks per step) when `wall`.
fn oscillator(integrator: IntegratorKind, wall: bool) -> Result<Problem<2, 1, Oscillator>, String> {
    let p = load_oscillator("oscillator")?;
    let obstacles = if wall {
        load_oscillator("oscillator_obstacle")?.obstacles
    } else {
        p.obstacles.clone()
    };
    Ok(Problem {
        integrator,
        obstacles,
        ..p
    })
}

/// The settings matched to OMPL's planner of `name`.
fn settings(name: &str) -> Option<(PlannerAlgorithm, PlannerSettings)> {
    let base = PlannerSettings {
        prob_contr: 1.0,
        goal_bias: 0.0,
        controls_per_extension: 1,
        ..PlannerSettings::default()
    };
    match name {
        "rrt" => Some((PlannerAlgorithm::Paper, base)),
        "sst" => Some((
            PlannerAlgorithm::Sst,
            PlannerSettings {
                sst: Some(SstParams {
                    selection_radius: 0.2,
                    pruning_radius: 0.1,
                    max_steps: 1,
                    cost_weight: None,
                }),
                ..base
            },
        )),
        _ => None,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [planner_name, propagator, iterations, repeats] = args.as_slice() else {
        return Err(USAGE.into());
    };
    let (algorithm, settings) = settings(planner_name).ok_or(USAGE)?;
    let integrator = match propagator.as_str() {
        "exact" | "wall" => IntegratorKind::Exact,
        "rk4" => IntegratorKind::Rk4 { steps: 1 },
        _ => return Err(USAGE.into()),
    };
    let iterations: usize = iterations.parse().map_err(|_| USAGE)?;
    let repeats: u64 = repeats.parse().map_err(|_| USAGE)?;
    if iterations == 0 || repeats == 0 {
        return Err(USAGE.into());
    }
    let problem = oscillator(integrator, propagator == "wall")?;
    let planner = ShippedPlanner::new(algorithm, &problem, &settings)?;
    let termination = Termination::iterations(iterations);
    let (mut walls, mut cpus) = (Vec::new(), Vec::new());
    let (mut nodes, mut best) = (0, f64::INFINITY);
    for seed in 1..=repeats {
        let (c0, t0) = (cpu_time(), Instant::now());
        let result = black_box(planner.plan(seed, &termination, &mut NoObserver));
        let wall = t0.elapsed();
        if let (Some(c0), Some(c1)) = (c0, cpu_time()) {
            cpus.push((c1 - c0).as_secs_f64());
        }
        walls.push(wall.as_secs_f64());
        if result.iterations != iterations {
            return Err(format!("ran {} iterations, not {iterations}", result.iterations).into());
        }
        nodes = result.tree.len();
        best = result.best_cost();
    }
    let (best_cpu, median_cpu) = if cpus.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        (minimum(&cpus), median(cpus))
    };
    println!(
        "side=project planner={planner_name} propagator={propagator} iterations={iterations} \
         repeats={repeats} nodes={nodes} best_J={best:.4} best_wall_s={:.6e} median_wall_s={:.6e} \
         best_cpu_s={best_cpu:.6e} median_cpu_s={median_cpu:.6e}",
        minimum(&walls),
        median(walls),
    );
    Ok(())
}
