//! `rrt-control experiment`: a named experiment of the problem file, summarised beside the
//! paper's figures.

use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use ocp::spec::PaperFigures;
use ocp::{Problem, ProblemDefinition, System, with_problem};
use serde::Serialize;

use super::opt;
use planners::Registry;
use rrt_control::budget::Budget;
use rrt_control::experiment::{
    PlannerSummary, TrialRecord, experiment, experiment_planners, record, run_planner_trials,
    trial_setups,
};
use rrt_control::progress::Progress;
use rrt_control::roster::Roster;

/// Arguments of `experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// Problem file, or a name in problems/ (e.g. `oscillator`).
    pub problem: String,
    /// Experiment name from the problem file (e.g. `single`, `random_starts`).
    pub name: String,
    /// Trials per planner (default: the experiment's `trials`).
    #[arg(long)]
    pub trials: Option<u32>,
    /// Run only these planner configurations (repeatable).
    #[arg(long = "planner")]
    pub planners: Vec<String>,
    /// Print the summary (and every trial) as JSON.
    #[arg(long)]
    pub json: bool,
    /// Also write the trials in OMPL's benchmark formats into DIR (<problem>.0.<NAME>.log
    /// and <problem>.db, for Planner Arena; no references, so no ratio columns).
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
}

#[derive(Serialize)]
struct ExperimentOutput<'a> {
    problem: &'a str,
    experiment: &'a str,
    seed: u64,
    trials: u32,
    summaries: Vec<PlannerSummary>,
    paper: Option<&'a PaperFigures>,
    records: Vec<TrialRecord>,
}

/// Run `experiment`.
pub fn run(args: &ExperimentArgs, budget: &Budget) -> Result<ExitCode> {
    let def = super::load(&args.problem)?;
    with_problem!(&def.problem, p => run_typed(&def, p, args, budget))
}

fn run_typed<const NX: usize, const NU: usize, S: System<NX, NU>>(
    def: &ProblemDefinition,
    problem: &Problem<NX, NU, S>,
    args: &ExperimentArgs,
    budget: &Budget,
) -> Result<ExitCode> {
    let exp = experiment(def, &args.name)?;
    rrt_control::guard::check_trials(args.trials)?;
    let trials = args.trials.unwrap_or(exp.trials);
    let names = if args.planners.is_empty() {
        experiment_planners(def, exp)
    } else {
        if let Some(twice) = args
            .planners
            .iter()
            .enumerate()
            .find_map(|(i, n)| args.planners[..i].contains(n).then_some(n))
        {
            anyhow::bail!("--planner {twice} is given twice (each planner runs once)");
        }
        args.planners.clone()
    };
    let roster = Roster::build(def, problem, &Registry::shipped())?;
    let planners = names
        .iter()
        .map(|n| roster.get(n))
        .collect::<Result<Vec<_>>>()?;
    roster.check_memory(&def.file, &names, u64::from(trials), budget)?;
    let setups = trial_setups(problem, exp, u64::from(trials))
        .map_err(|e| anyhow::anyhow!("{}: experiment `{}`: {e}", def.file.display(), args.name))?;
    let mut records = Vec::new();
    let mut summaries = Vec::new();
    for (name, planner) in names.iter().zip(planners) {
        let progress = Progress::new(name, setups.len() as u64, args.json);
        let recs = run_planner_trials(planner, &setups, budget, &progress, |s, r, t| {
            record(&args.name, name, s, r, t)
        });
        progress.finish();
        summaries.push(PlannerSummary::of(&args.name, name, &recs));
        records.extend(recs);
    }
    if let Some(out) = &args.out {
        let export = rrt_control::compare::ompl_export::ExportExperiment {
            name: args.name.clone(),
            starts: match exp.starts {
                ocp::spec::StartsSpec::X0 => "x0".into(),
                ocp::spec::StartsSpec::Uniform => "uniform".into(),
            },
            trials,
            seed: exp.seed,
            planners: names.clone(),
        };
        let files = rrt_control::compare::ompl_export::write_experiment_report(
            out,
            def,
            problem,
            export,
            records.clone(),
        )?;
        if !args.json {
            println!("wrote {}/ ({})", out.display(), files.join(", "));
        }
    }
    if args.json {
        let out = ExperimentOutput {
            problem: &def.name,
            experiment: &args.name,
            seed: exp.seed,
            trials,
            summaries,
            paper: exp.paper.as_ref(),
            records,
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "experiment `{}` on `{}`: {} trials per planner, seed {}",
            args.name, def.name, trials, exp.seed
        );
        print!("{}", summary_table(&summaries, exp.paper.as_ref()));
        let unfinished: usize = summaries.iter().map(|s| s.unfinished).sum();
        if unfinished > 0 {
            println!(
                "unfinished: the --time-limit ran out; {unfinished} trials were cut short or not \
                 started and are left out of the table"
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The terminal table of an experiment: one row per planner, then the paper's row.
pub fn summary_table(summaries: &[PlannerSummary], paper: Option<&PaperFigures>) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "{:<16} {:>7} {:>17} {:>10} {:>8} {:>7} {:>8} {:>8}\n",
        "planner", "trials", "success (95% CI)", "it. mean", "it. med", "steps", "J mean", "J med"
    ));
    for s in summaries {
        let ci = format!(
            "{:.1}% ({:.0}-{:.0})",
            100.0 * s.success.rate,
            100.0 * s.success.lower,
            100.0 * s.success.upper
        );
        out.push_str(&format!(
            "{:<16} {:>7} {:>17} {:>10} {:>8} {:>7} {:>8} {:>8}\n",
            s.planner,
            s.success.trials,
            ci,
            opt(s.first_iteration.map(|v| v.mean), 1),
            opt(s.first_iteration.map(|v| v.median), 0),
            opt(s.first_steps.map(|v| v.mean), 1),
            opt(s.first_cost.map(|v| v.mean), 3),
            opt(s.first_cost.map(|v| v.median), 3),
        ));
    }
    if let Some(p) = paper {
        out.push_str(&format!(
            "{:<16} {:>7} {:>17} {:>10} {:>8} {:>7} {:>8} {:>8}\n",
            "(the paper)",
            p.trials.map_or("-".into(), |t| t.to_string()),
            opt(p.success_rate.map(|r| 100.0 * r), 0)
                + if p.success_rate.is_some() { "%" } else { "" },
            opt(p.iterations, 0),
            "-",
            opt(p.steps, 0),
            opt(p.cost, 3),
            "-",
        ));
    }
    out
}
