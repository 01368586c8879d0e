//! `rrt-control compare`: the command line over [`rrt_control::compare`].

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use planners::Registry;
use rrt_control::budget::Budget;
use rrt_control::compare::{CompareOptions, compare, terminal_table};

/// Arguments of `compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Problem file, or a name in problems/ (e.g. `oscillator`).
    pub problem: String,
    /// Output directory (default: reports/<problem>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Trials per planner in every experiment (default: each experiment's `trials`).
    #[arg(long)]
    pub trials: Option<u32>,
    /// Exit non-zero, naming each failure, when a gap check of the problem file fails.
    #[arg(long)]
    pub check: bool,
    /// Do not write the Rerun recording.
    #[arg(long)]
    pub no_rrd: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run `compare`.
pub fn run(args: &CompareArgs, budget: &Budget) -> Result<ExitCode> {
    let registry = Registry::shipped();
    let def = rrt_control::load(&args.problem, &registry)?;
    let options = CompareOptions {
        out_dir: args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("reports").join(&def.name)),
        trials: args.trials,
        rrd: !args.no_rrd,
        progress: !args.quiet,
        command: format!("rrt-control compare {}", args.problem),
        budget: *budget,
    };
    let outcome = compare(&def, &registry, &options)?;
    print!("{}", terminal_table(&outcome.summary));
    println!(
        "wrote {}/ ({})",
        outcome.out_dir.display(),
        outcome.summary.files.join(", ")
    );
    let failed = outcome.failed_checks();
    if args.check && !failed.is_empty() {
        for c in &failed {
            eprintln!("check failed: {}", c.describe());
        }
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
