//! Parameter sweeps: a grid of planner configurations (planner keys × values, see
//! [`grid`]) run on one experiment of a problem file through the comparison pipeline, so a
//! sweep has the same per-trial results, gap references, report tables, CSVs, OMPL database
//! and figures as `compare`, plus the cells ranked by their median ratio ([`rank`]).
//!
//! A sweep can be split into deterministic shards of its (cell, trial) list ([`shard`]),
//! run anywhere (e.g. as a Slurm job array, [`slurm`]) and merged: the merged report is the
//! one the unsharded run writes, timings aside.

pub mod grid;
pub mod plan;
pub mod rank;
pub mod shard;
pub mod slurm;

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use anyhow::Result;
use planners::Registry;

pub use self::plan::Sweep;
use self::rank::RankedCell;
use crate::compare::{
    CompareHooks, CompareOptions, CompareOutcome, ExperimentResult, TrialRow, compare_with,
};
use crate::experiment::TrialRecord;
use crate::output::{report_file, write_atomic};

/// How a sweep's report is written.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// The report folder.
    pub out_dir: PathBuf,
    /// Write the Rerun recording of the showcase trial.
    pub rrd: bool,
    /// Show progress bars.
    pub progress: bool,
    /// The command's wall-clock deadline and memory cap (`--time-limit`, `--max-memory`).
    pub budget: crate::budget::Budget,
}

/// What a sweep produced.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// The comparison of the cells.
    pub compare: CompareOutcome,
    /// The cells, best first.
    pub ranked: Vec<RankedCell>,
}

/// Run `sweep` (or, with `records`, report the trials already run by its shards, in the
/// order of [`Sweep::items`]) and write its report: the comparison's files plus sweep.md
/// and sweep.csv, the ranking.
pub fn report(
    sweep: &Sweep,
    registry: &Registry,
    options: &SweepOptions,
    records: Option<Vec<TrialRecord>>,
) -> Result<SweepOutcome> {
    let mut compare_options = CompareOptions::new(&options.out_dir);
    compare_options.rrd = options.rrd;
    compare_options.progress = options.progress;
    compare_options.command = sweep.command.clone();
    compare_options.budget = options.budget;
    let ranked = RefCell::new(Vec::new());
    let extra = |dir: &Path, _: &[ExperimentResult], rows: &[TrialRow]| -> Result<Vec<String>> {
        let r = rank::rank(&sweep.cells, rows);
        write_atomic(
            &report_file(dir, "sweep.md")?,
            rank::markdown(
                &r,
                sweep.grid.description.as_deref(),
                &sweep.command,
                &sweep.experiment,
                sweep.trials,
            )
            .as_bytes(),
        )?;
        write_atomic(&report_file(dir, "sweep.csv")?, &rank::csv(&r)?)?;
        *ranked.borrow_mut() = r;
        Ok(vec!["sweep.md".into(), "sweep.csv".into()])
    };
    let hooks = CompareHooks {
        records: records.map(|r| vec![r]),
        extra_files: Some(&extra),
    };
    let compare = compare_with(&sweep.def, registry, &compare_options, &hooks)?;
    Ok(SweepOutcome {
        compare,
        ranked: ranked.into_inner(),
    })
}

/// The terminal lines of the best `top` cells.
pub fn ranking_table(ranked: &[RankedCell], top: usize) -> String {
    let mut out = format!(
        "{:>4}  {:<48} {:>8} {:>10} {:>21} {:>9}\n",
        "rank", "cell", "success", "ratio med", "95% bootstrap CI", "J med"
    );
    for r in ranked.iter().take(top) {
        out.push_str(&format!(
            "{:>4}  {:<48} {:>8} {:>10} {:>21} {:>9}\n",
            r.rank.map_or("-".into(), |k| k.to_string()),
            r.cell,
            format!("{}/{}", r.success.successes, r.success.trials),
            r.median_ratio.map_or("-".into(), |v| format!("{v:.4}")),
            r.ci.map_or("-".into(), |(a, b)| format!("{a:.4} - {b:.4}")),
            r.median_cost.map_or("-".into(), |v| format!("{v:.4}")),
        ));
    }
    out
}
