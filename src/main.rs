//! `rrt-control`: run the paper's sampled-control RRT and its variants, and measure them
//! against optimal-control references.

mod cmd;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Sampled-control RRT for optimal control, measured against Pontryagin and QP references.
#[derive(Debug, Parser)]
#[command(name = "rrt-control", version, about, long_about = None)]
struct Cli {
    /// Worker threads for trials (default: every core). Results do not depend on it.
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
    /// Wall-clock limit of the whole command (e.g. 90, 90s, 5m, 2h). Planner runs and
    /// reference searches stop at it; trials it cut short or left unstarted are marked
    /// unfinished in the output, and `compare --check` fails on them.
    #[arg(long, global = true, value_name = "DURATION", value_parser = parse_time_limit)]
    time_limit: Option<std::time::Duration>,
    /// Most memory the search trees of the trials running at once may take, estimated
    /// before any trial runs (e.g. 512M, 4G; default: half the machine's memory).
    #[arg(long, global = true, value_name = "SIZE", value_parser = parse_memory)]
    max_memory: Option<u64>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan once and print the first solution's iterations, steps and cost.
    Run(cmd::run::RunArgs),
    /// Run a named experiment of the problem file (many seeded trials) and summarise it.
    Experiment(cmd::experiment::ExperimentArgs),
    /// The optimal references at a horizon: Pontryagin and the QP, side by side.
    Reference(cmd::reference::ReferenceArgs),
    /// The comparison: every experiment and planner against the references, with gaps,
    /// checks, report files and a Rerun recording under reports/<problem>/.
    Compare(cmd::compare::CompareArgs),
    /// A grid of planner configurations on one experiment: whole, one shard (--shard i/n)
    /// or a Slurm job array (--slurm N); the report of compare plus the ranked cells.
    Sweep(cmd::sweep::SweepArgs),
    /// The shards of a sweep into its report (refuses missing or duplicated shards).
    Merge(cmd::merge::MergeArgs),
}

fn parse_time_limit(s: &str) -> Result<std::time::Duration, String> {
    rrt_control::budget::parse_time_limit(s).map_err(|e| e.to_string())
}

fn parse_memory(s: &str) -> Result<u64, String> {
    rrt_control::budget::parse_memory(s).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.threads {
        if let Err(e) = rrt_control::guard::check_threads(n) {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: cannot set up {n} worker threads: {e}");
            return ExitCode::FAILURE;
        }
    }
    let budget = rrt_control::budget::Budget::new(cli.time_limit, cli.max_memory);
    // The reference searches (best horizon, SCP) stop at the same deadline.
    reference::deadline::set_deadline(budget.deadline);
    let outcome = match &cli.command {
        Command::Run(args) => cmd::run::run(args, &budget),
        Command::Experiment(args) => cmd::experiment::run(args, &budget),
        Command::Reference(args) => cmd::reference::run(args, &budget),
        Command::Compare(args) => cmd::compare::run(args, &budget),
        Command::Sweep(args) => cmd::sweep::run(args, &budget),
        Command::Merge(args) => cmd::merge::run(args, &budget),
    };
    match outcome {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
