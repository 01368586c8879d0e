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
//! per step (as bench/ompl/oscillator.cpp's `wall`). Prints the key=value line of
//! bench/ompl/oscillator.cpp (`benches/support/peer.rs`, shared with `peer_forest`): best and
//! median per-run wall and on-CPU (`CLOCK_THREAD_CPUTIME_ID`) times over REPEATS runs (seeds
//! 1..=REPEATS), and the nodes, best cost and rejected children of the last run.

#[path = "../benches/support/cpu_time.rs"]
mod cpu_time;
#[path = "../benches/support/peer.rs"]
mod peer;

use std::path::Path;

use ocp::{IntegratorKind, Oscillator, Problem};
use planners::ShippedPlanner;

const USAGE: &str = "usage: peer_oscillator rrt|sst exact|rk4|wall ITERATIONS REPEATS";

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

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [planner_name, propagator, iterations, repeats] = args.as_slice() else {
        return Err(USAGE.into());
    };
    // OMPL's SST defaults.
    let (algorithm, settings) = peer::matched_settings(planner_name, 0.2, 0.1).ok_or(USAGE)?;
    let integrator = match propagator.as_str() {
        "exact" | "wall" => IntegratorKind::Exact,
        "rk4" => IntegratorKind::Rk4 { steps: 1 },
        _ => return Err(USAGE.into()),
    };
    let (iterations, repeats) = peer::counts(iterations, repeats).ok_or(USAGE)?;
    let problem = oscillator(integrator, propagator == "wall")?;
    let planner = ShippedPlanner::new(algorithm, &problem, &settings)?;
    let timing = peer::time_runs(&planner, iterations, repeats)?;
    println!(
        "{}",
        timing.line(planner_name, propagator, iterations, repeats)
    );
    Ok(())
}
