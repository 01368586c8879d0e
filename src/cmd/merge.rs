//! `rrt-control merge`: the shards of a sweep into its report, the same files as the
//! unsharded sweep (timings aside); refuses missing, duplicated or foreign shards.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use planners::Registry;
use rrt_control::sweep::shard::{collect, shard_paths};
use rrt_control::sweep::{Sweep, SweepOptions, grid::Grid, ranking_table, report};

/// Arguments of `merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Folders of shard files (shard-*-of-*.json), or the files themselves.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The report folder (default: the sweep's, reports/<problem>-sweep-<grid>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write the Rerun recording of the showcase trial.
    #[arg(long)]
    pub rrd: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run `merge`.
pub fn run(args: &MergeArgs, budget: &rrt_control::budget::Budget) -> Result<ExitCode> {
    let started = Instant::now();
    let collected = collect(&shard_paths(&args.dirs)?)?;
    let registry = Registry::shipped();
    let def = rrt_control::load(&collected.problem, &registry)?;
    let grid_path = PathBuf::from(&collected.grid);
    let grid = Grid::load(&grid_path)?;
    let sweep = Sweep::new(
        &def,
        grid,
        Some(collected.trials),
        &registry,
        &collected.problem,
        &collected.grid,
    )?;
    let records = collected.records(&sweep)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| super::sweep::default_out(&def.name, &grid_path));
    let options = SweepOptions {
        out_dir: out,
        rrd: args.rrd,
        progress: !args.quiet,
        budget: *budget,
    };
    let outcome = report(&sweep, &registry, &options, Some(records))?;
    print!("{}", ranking_table(&outcome.ranked, 10));
    let seconds = &collected.shard_seconds;
    println!(
        "merged {} shards (trials per shard: {:.2}-{:.2} s) in {:.2} s; wrote {}/ ({})",
        collected.shards,
        seconds.iter().copied().fold(f64::INFINITY, f64::min),
        seconds.iter().copied().fold(0.0, f64::max),
        started.elapsed().as_secs_f64(),
        outcome.compare.out_dir.display(),
        outcome.compare.summary.files.join(", ")
    );
    Ok(ExitCode::SUCCESS)
}
