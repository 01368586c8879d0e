//! Time per iteration of every planner of a problem file at its own budget, one core:
//! `cargo run --release -p planners --example planner_speed -- problems/oscillator_u2.toml [SEEDS]`.
//! Prints per planner the median wall time, µs per iteration, nodes, improvements and
//! pruned counts (criterion's figures are in `cargo bench -p planners`).

use std::path::Path;
use std::time::Instant;

use ocp::with_problem;
use planners::{NoObserver, PlannerEntry, Registry, trial_seed};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = args
        .first()
        .map_or("problems/oscillator_u2.toml", String::as_str);
    let seeds: u64 = args.get(1).map_or(Ok(3), |s| s.parse())?;
    let def = ocp::load_problem(Path::new(file))?;
    let registry = Registry::shipped();
    println!(
        "{:<14} {:>9} {:>10} {:>9} {:>7} {:>9} {:>10}",
        "planner", "iter", "time (s)", "µs/iter", "nodes", "improv.", "best J"
    );
    for (name, table) in &def.spec.planners {
        let max_iter = with_problem!(&def.problem, p => p.max_iter());
        let entry = PlannerEntry::parse(table, max_iter)?;
        let built = registry.build(&entry, &def.problem)?;
        let planner = built
            .downcast::<2, 1>()
            .ok_or("not 2 states and 1 control")?;
        let ocp::AnyProblem::Oscillator(p) = &def.problem else {
            return Err("an oscillator problem, please".into());
        };
        let x0 = p.x0;
        let mut times = Vec::new();
        let mut last = None;
        for k in 0..seeds {
            let t0 = Instant::now();
            let r = planner.plan_dyn(&x0, trial_seed(1, k), &entry.termination, &mut NoObserver);
            times.push(t0.elapsed().as_secs_f64());
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        let t = times[times.len() / 2];
        let r = last.ok_or("no seeds")?;
        println!(
            "{:<14} {:>9} {:>10.4} {:>9.3} {:>7} {:>9} {:>10.4}",
            name,
            r.iterations,
            t,
            1e6 * t / r.iterations as f64,
            r.tree.len(),
            r.history.len(),
            r.best_cost()
        );
    }
    Ok(())
}
