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
    let outcome = match &cli.command {
        Command::Run(args) => cmd::run::run(args),
        Command::Experiment(args) => cmd::experiment::run(args),
        Command::Reference(args) => cmd::reference::run(args),
        Command::Compare(args) => cmd::compare::run(args),
        Command::Sweep(args) => cmd::sweep::run(args),
        Command::Merge(args) => cmd::merge::run(args),
    };
    match outcome {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
