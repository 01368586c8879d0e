//! `rrt-control sweep`: a grid of planner configurations on one experiment, whole, as one
//! shard of it, or as a Slurm job array (see [`rrt_control::sweep`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use planners::Registry;
use rrt_control::sweep::shard::{ShardSpec, run_shard};
use rrt_control::sweep::slurm::{SlurmJob, SlurmOptions, submit, write_scripts};
use rrt_control::sweep::{Sweep, SweepOptions, grid::Grid, ranking_table, report};

/// Arguments of `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Problem file, or a name in problems/ (e.g. `oscillator_u2`).
    pub problem: String,
    /// The grid file (see problems/grids/).
    #[arg(long, value_name = "FILE")]
    pub grid: PathBuf,
    /// Output folder: the report (default: reports/<problem>-sweep-<grid>/); with --shard
    /// the folder of the partial files (default: the report folder's name + `.shards`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Trials per cell (default: the grid's `trials`, else the experiment's).
    #[arg(long)]
    pub trials: Option<u32>,
    /// Run only shard i of n of the (cell, trial) list and write its partial file.
    #[arg(long, value_name = "I/N", conflicts_with = "slurm")]
    pub shard: Option<ShardSpec>,
    /// Write a Slurm job array of N shards and the dependent merge into <out>.slurm/.
    #[arg(long, value_name = "N")]
    pub slurm: Option<usize>,
    /// With --slurm: submit the jobs (sbatch).
    #[arg(long, requires = "slurm")]
    pub submit: bool,
    /// With --submit: wait until the merge job has finished (sbatch --wait).
    #[arg(long, requires = "submit")]
    pub wait: bool,
    /// With --slurm: the partition (sbatch --partition).
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// With --slurm: the time limit of each task (sbatch --time, e.g. 00:10:00).
    #[arg(long, requires = "slurm")]
    pub time: Option<String>,
    /// With --slurm: the memory of each task (sbatch --mem, e.g. 2G).
    #[arg(long, requires = "slurm")]
    pub mem: Option<String>,
    /// With --slurm: CPUs per task (sbatch --cpus-per-task; the shard uses that many threads).
    #[arg(long, requires = "slurm")]
    pub cpus_per_task: Option<u32>,
    /// With --slurm: any other sbatch option, verbatim (repeatable, e.g. --sbatch=--account=abc).
    #[arg(
        long = "sbatch",
        value_name = "OPTION",
        requires = "slurm",
        allow_hyphen_values = true
    )]
    pub sbatch: Vec<String>,
    /// Write the Rerun recording of the showcase trial.
    #[arg(long)]
    pub rrd: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The default report folder of a sweep.
pub fn default_out(problem: &str, grid: &Path) -> PathBuf {
    let stem = grid
        .file_stem()
        .map_or_else(|| "grid".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("reports").join(format!("{problem}-sweep-{stem}"))
}

/// `dir` with `suffix` appended to its last component.
pub fn sibling(dir: &Path, suffix: &str) -> PathBuf {
    let mut s = dir.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// Run `sweep`.
pub fn run(args: &SweepArgs, budget: &rrt_control::budget::Budget) -> Result<ExitCode> {
    let started = Instant::now();
    let registry = Registry::shipped();
    let def = rrt_control::load(&args.problem, &registry)?;
    let grid = Grid::load(&args.grid)?;
    let grid_arg = args.grid.display().to_string();
    let sweep = Sweep::new(&def, grid, args.trials, &registry, &args.problem, &grid_arg)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&def.name, &args.grid));
    let items = sweep.items().len();
    if let Some(spec) = args.shard {
        let dir = if args.out.is_some() {
            out
        } else {
            sibling(&out, ".shards")
        };
        let path = run_shard(
            &sweep,
            &registry,
            budget,
            spec,
            &args.problem,
            &grid_arg,
            &dir,
        )?;
        println!(
            "shard {spec}: {} of {items} trials ({} cells x {} trials) in {:.2} s -> {}",
            spec.slice(&sweep.items()).len(),
            sweep.cells.len(),
            sweep.trials,
            started.elapsed().as_secs_f64(),
            path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(n) = args.slurm {
        anyhow::ensure!(
            (1..=rrt_control::sweep::shard::MAX_SHARDS).contains(&n),
            "--slurm {n}: the number of shards must be in 1..={}",
            rrt_control::sweep::shard::MAX_SHARDS
        );
        let abs = |p: &Path| -> Result<PathBuf> {
            Ok(if p.is_absolute() {
                p.to_path_buf()
            } else {
                std::env::current_dir()
                    .context("cannot read the current directory")?
                    .join(p)
            })
        };
        let mut sweep_args = vec![args.problem.clone(), "--grid".into(), grid_arg.clone()];
        if let Some(t) = args.trials {
            sweep_args.extend(["--trials".into(), t.to_string()]);
        }
        let job = SlurmJob {
            dir: abs(&sibling(&out, ".slurm"))?,
            shards: n,
            workdir: std::env::current_dir().context("cannot read the current directory")?,
            binary: std::env::current_exe().context("cannot find this program's path")?,
            sweep_args,
            out: abs(&out)?,
            name: format!("rrt-{}", def.name),
        };
        let options = SlurmOptions {
            partition: args.partition.clone(),
            time: args.time.clone(),
            mem: args.mem.clone(),
            cpus_per_task: args.cpus_per_task,
            extra: args.sbatch.clone(),
        };
        let files = write_scripts(&job, &options)?;
        println!(
            "wrote {} ({n} shards of {items} trials; run submit.sh on the cluster, or --submit)",
            files
                .iter()
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        if args.submit {
            let (array, merge) = submit(&job, args.wait)?;
            println!(
                "submitted array job {array} ({n} tasks) and merge job {merge} (afterok:{array})"
            );
            if args.wait {
                println!("merge job {merge} finished: {}", job.out.display());
            }
        }
        return Ok(ExitCode::SUCCESS);
    }
    let options = SweepOptions {
        out_dir: out,
        rrd: args.rrd,
        progress: !args.quiet,
        budget: *budget,
    };
    let outcome = report(&sweep, &registry, &options, None)?;
    print!("{}", ranking_table(&outcome.ranked, 10));
    println!(
        "{} cells x {} trials in {:.2} s; wrote {}/ ({})",
        sweep.cells.len(),
        sweep.trials,
        started.elapsed().as_secs_f64(),
        outcome.compare.out_dir.display(),
        outcome.compare.summary.files.join(", ")
    );
    Ok(ExitCode::SUCCESS)
}
