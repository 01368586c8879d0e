//! `rrt-control run`: one plan.

use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use ocp::{Problem, ProblemDefinition, System, with_problem};
use serde::Serialize;

use planners::Registry;
use rrt_control::budget::Budget;
use rrt_control::experiment::{TrialSetup, record_polished, run_trial};
use rrt_control::roster::Roster;

/// Arguments of `run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Problem file, or a name in problems/ (e.g. `oscillator`).
    pub problem: String,
    /// Planner configuration from the problem file (default: the first one, by name).
    #[arg(long)]
    pub planner: Option<String>,
    /// Planner seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the result as JSON (with the path's states and controls).
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct RunOutput<'a> {
    problem: &'a str,
    #[serde(flatten)]
    record: rrt_control::experiment::TrialRecord,
    stop_reason: String,
    /// Children rejected because a checked state collides (only for problems with obstacles).
    #[serde(skip_serializing_if = "Option::is_none")]
    rejected_collision: Option<usize>,
    path_states: Vec<Vec<f64>>,
    path_controls: Vec<Vec<f64>>,
}

/// Run `run`.
pub fn run(args: &RunArgs, budget: &Budget) -> Result<ExitCode> {
    let def = super::load(&args.problem)?;
    with_problem!(&def.problem, p => run_typed(&def, p, args, budget))
}

fn run_typed<const NX: usize, const NU: usize, S: System<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    args: &RunArgs,
    budget: &Budget,
) -> Result<ExitCode> {
    let name = match &args.planner {
        Some(n) => n.clone(),
        None => def.spec.planners.keys().next().cloned().ok_or_else(|| {
            anyhow::anyhow!("{}: the file defines no [planners]", def.file.display())
        })?,
    };
    let roster = Roster::build(def, problem, &Registry::shipped())?;
    let planner = roster.get(&name)?;
    roster.check_memory(&def.file, std::slice::from_ref(&name), 1, budget)?;
    let setup = TrialSetup {
        trial: 0,
        seed: args.seed,
        start: problem.x0,
    };
    let termination = budget.trial_termination(&planner.entry.termination);
    let (result, seconds) = run_trial(planner.planner.as_ref(), &termination, &setup);
    let polish = planner.entry.polish;
    let rec = record_polished(problem, "run", &name, polish, &setup, &result, seconds);
    if args.json {
        let out = RunOutput {
            problem: &def.name,
            record: rec,
            stop_reason: rrt_control::compare::stop_reason_name(result.stop_reason).into(),
            rejected_collision: (!problem.obstacles.is_empty())
                .then_some(result.rejected_collision),
            path_states: result
                .best
                .as_ref()
                .map(|b| {
                    b.states
                        .iter()
                        .map(|x| x.iter().copied().collect())
                        .collect()
                })
                .unwrap_or_default(),
            path_controls: result
                .best
                .as_ref()
                .map(|b| {
                    b.controls
                        .iter()
                        .map(|u| u.iter().copied().collect())
                        .collect()
                })
                .unwrap_or_default(),
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("problem {}  planner {}  seed {}", def.name, name, args.seed);
        match &result.first {
            Some(first) => {
                println!("success: yes");
                println!(
                    "first solution after {} iterations: {} steps, J = {:.4}",
                    first.iteration, first.steps, first.cost
                );
                if let Some(best) = result
                    .best
                    .as_ref()
                    .filter(|b| b.iteration != first.iteration)
                {
                    println!(
                        "best solution (iteration {}): {} steps, J = {:.4}",
                        best.iteration, best.steps, best.cost
                    );
                }
            }
            None => println!("success: no"),
        }
        if let Some(last) = result.history.last().filter(|h| h.connected_steps > 0) {
            println!(
                "the best path's last {} of {} steps are a goal connection (exact steering)",
                last.connected_steps, last.steps
            );
        }
        if let Some(p) = &rec.polished {
            match &p.rejected_because {
                None => println!(
                    "polished ({}, {}): J = {:.6} (raw {:.4}), same {} steps",
                    p.solver,
                    p.status,
                    p.cost,
                    p.raw_cost,
                    p.controls.len()
                ),
                Some(why) => println!("polish ({}) not accepted: {why}", p.solver),
            }
        }
        println!(
            "{} iterations, {} nodes, stopped: {}, {:.3} ms",
            result.iterations,
            result.tree.len(),
            rrt_control::compare::stop_reason_name(result.stop_reason),
            seconds * 1e3
        );
        if !problem.obstacles.is_empty() {
            println!(
                "{} children rejected for collisions with {} obstacles",
                result.rejected_collision,
                problem.obstacles.len()
            );
        }
        if rec.unfinished {
            println!("unfinished: the --time-limit ran out before the planner's own budget");
        }
    }
    Ok(ExitCode::SUCCESS)
}
