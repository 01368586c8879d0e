//! What the project's sides of the OMPL comparison share (the examples `peer_oscillator` and
//! `peer_forest`, `bench/ompl/run.sh`): the settings matched to OMPL's planners, and REPEATS
//! timed runs of exactly ITERATIONS iterations, one thread. Include with `#[path]` beside
//! `cpu_time.rs` (as `mod cpu_time`).

use std::hint::black_box;
use std::time::Instant;

use ocp::System;
use planners::{
    NoObserver, PlannerAlgorithm, PlannerSettings, ShippedPlanner, SstParams, Termination,
};

use crate::cpu_time::cpu_time;

/// The settings matched to OMPL's planner `name`: `rrt` is the paper's planner as
/// control::RRT (uniform continuous controls, no goal bias, one control per extension);
/// `sst` is SST with one control held for one step per iteration and the given radii.
pub fn matched_settings(
    name: &str,
    selection_radius: f64,
    pruning_radius: f64,
) -> Option<(PlannerAlgorithm, PlannerSettings)> {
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
                    selection_radius,
                    pruning_radius,
                    max_steps: 1,
                    cost_weight: None,
                }),
                ..base
            },
        )),
        _ => None,
    }
}

/// ITERATIONS and REPEATS, both at least 1.
pub fn counts(iterations: &str, repeats: &str) -> Option<(usize, u64)> {
    let iterations: usize = iterations.parse().ok()?;
    let repeats: u64 = repeats.parse().ok()?;
    (iterations > 0 && repeats > 0).then_some((iterations, repeats))
}

/// The timed runs: best and median per-run wall and on-CPU (`CLOCK_THREAD_CPUTIME_ID`) times
/// over seeds 1..=REPEATS, and of the last run its nodes, best cost and rejected children.
pub struct Timing {
    pub nodes: usize,
    pub best: f64,
    pub rejected_box: usize,
    pub rejected_collision: usize,
    pub best_wall: f64,
    pub median_wall: f64,
    pub best_cpu: f64,
    pub median_cpu: f64,
}

/// Run `planner` for exactly `iterations` iterations (no stop at the first solution) with
/// seeds 1..=`repeats`.
pub fn time_runs<const NX: usize, const NU: usize, S: System<NX, NU>>(
    planner: &ShippedPlanner<NX, NU, S>,
    iterations: usize,
    repeats: u64,
) -> Result<Timing, String> {
    let termination = Termination::iterations(iterations);
    let (mut walls, mut cpus) = (Vec::new(), Vec::new());
    let mut last = None;
    for seed in 1..=repeats {
        let (c0, t0) = (cpu_time(), Instant::now());
        let result = black_box(planner.plan(seed, &termination, &mut NoObserver));
        let wall = t0.elapsed();
        if let (Some(c0), Some(c1)) = (c0, cpu_time()) {
            cpus.push((c1 - c0).as_secs_f64());
        }
        walls.push(wall.as_secs_f64());
        if result.iterations != iterations {
            return Err(format!(
                "ran {} iterations, not {iterations}",
                result.iterations
            ));
        }
        last = Some(result);
    }
    let r = last.ok_or("no repeats")?;
    let (best_cpu, median_cpu) = if cpus.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        (minimum(&cpus), median(cpus))
    };
    Ok(Timing {
        nodes: r.tree.len(),
        best: r.best_cost(),
        rejected_box: r.rejected_out_of_bounds,
        rejected_collision: r.rejected_collision,
        best_wall: minimum(&walls),
        median_wall: median(walls),
        best_cpu,
        median_cpu,
    })
}

impl Timing {
    /// The key=value line both sides print (bench/ompl/ratios.py reads it; the counts of
    /// children discarded at the state box and at an obstacle close it).
    pub fn line(&self, planner: &str, propagator: &str, iterations: usize, repeats: u64) -> String {
        format!(
            "side=project planner={planner} propagator={propagator} iterations={iterations} \
             repeats={repeats} nodes={} best_J={:.4} best_wall_s={:.6e} median_wall_s={:.6e} \
             best_cpu_s={:.6e} median_cpu_s={:.6e} rejected_box={} rejected_collision={}",
            self.nodes,
            self.best,
            self.best_wall,
            self.median_wall,
            self.best_cpu,
            self.median_cpu,
            self.rejected_box,
            self.rejected_collision
        )
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn minimum(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}
