//! The project's side of the OMPL comparison on the forest (`bench/ompl/run.sh`, the `forest`
//! cases): `problems/double_integrator_2d_forest.toml` as it is (the planar double integrator,
//! the exact zero-order-hold step of dt = 1, the five rectangles checked at 8 instants per
//! step, the time-energy cost), with the paper's planner (as OMPL's control::RRT: uniform
//! continuous controls, no goal bias, one control per extension) or SST (one control held for
//! one step per iteration, no goal bias, the file's radii: selection 1.0, pruning 0.3), for
//! exactly ITERATIONS iterations (no stop at the first solution), one thread:
//!
//! `cargo run --release -p planners --example peer_forest -- rrt|sst forest ITERATIONS REPEATS`
//!
//! Prints the key=value line of bench/ompl/forest.cpp (and peer_oscillator): best and median
//! per-run wall and on-CPU (`CLOCK_THREAD_CPUTIME_ID`) times over REPEATS runs (seeds
//! 1..=REPEATS), and of the last run the nodes, the best cost and the children discarded for
//! leaving the state box at the knot (`rejected_box`) and for an obstacle at a checked instant
//! (`rejected_collision`), which OMPL's side counts in its validity checker.
//!
//! `peer_forest verdicts N` prints N random steps (x, y, vx, vy uniform in the state box, ax, ay
//! uniform in the control box, seed 1) and the project's verdict on each (0 valid, 1 the knot
//! leaves the state box, 2 an obstacle at a checked instant), for `forest_ompl verdicts FILE`,
//! which replays them through OMPL's propagateWhileValid and counts the disagreements.

#[path = "../benches/support/cpu_time.rs"]
mod cpu_time;
#[path = "../benches/support/peer.rs"]
mod peer;

use std::fmt::Write as _;
use std::path::Path;

use ocp::nalgebra::SVector;
use ocp::{ExpressionProblem, ExpressionSystem, Problem};
use planners::rand::{Rng, SeedableRng};
use planners::{ChaCha8Rng, Rejection, ShippedPlanner, Stepper};

const USAGE: &str = "usage: peer_forest rrt|sst forest ITERATIONS REPEATS | peer_forest verdicts N";

type Forest = Problem<4, 2, ExpressionSystem<4, 2>>;

fn forest() -> Result<Forest, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems/double_integrator_2d_forest.toml");
    let def = ocp::load_problem(&path).map_err(|e| e.to_string())?;
    let ocp::AnyProblem::Expression(ExpressionProblem::X4U2(p)) = def.problem else {
        return Err(format!(
            "{} is not a system of 4 states and 2 controls",
            path.display()
        ));
    };
    Ok(p)
}

/// N random steps and the project's verdict on each, one per line.
fn verdicts(problem: &Forest, n: usize) -> Result<String, Box<dyn std::error::Error>> {
    let stepper = Stepper::new(problem)?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut out = String::new();
    for _ in 0..n {
        let x = SVector::<f64, 4>::from_fn(|i, _| {
            rng.random_range(problem.state_box.min[i]..problem.state_box.max[i])
        });
        let u = SVector::<f64, 2>::from_fn(|i, _| {
            rng.random_range(problem.control_box.min[i]..problem.control_box.max[i])
        });
        let verdict = match stepper.step(&x, 0.0, &u) {
            Ok(_) => 0,
            Err(Rejection::OutOfBounds) => 1,
            Err(Rejection::Collision) => 2,
            Err(Rejection::Integration) => return Err("the exact step failed".into()),
        };
        writeln!(
            out,
            "{:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {verdict}",
            x[0], x[1], x[2], x[3], u[0], u[1]
        )?;
    }
    Ok(out)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let problem = forest()?;
    if let [mode, n] = args.as_slice()
        && mode == "verdicts"
    {
        let n: usize = n.parse().map_err(|_| USAGE)?;
        print!("{}", verdicts(&problem, n)?);
        return Ok(());
    }
    let [planner_name, propagator, iterations, repeats] = args.as_slice() else {
        return Err(USAGE.into());
    };
    // The forest file's SST radii.
    let (algorithm, settings) = peer::matched_settings(planner_name, 1.0, 0.3).ok_or(USAGE)?;
    if propagator != "forest" {
        return Err(USAGE.into());
    }
    let (iterations, repeats) = peer::counts(iterations, repeats).ok_or(USAGE)?;
    let planner = ShippedPlanner::new(algorithm, &problem, &settings)?;
    let timing = peer::time_runs(&planner, iterations, repeats)?;
    println!(
        "{}",
        timing.line(planner_name, propagator, iterations, repeats)
    );
    Ok(())
}
