//! The comparison as a library: every experiment of a problem file for every planner it
//! lists (shipped or registered by a researcher, see [`planners::Registry`]), the references
//! at each successful trial's own horizon and at the best horizon, the gaps, the gap checks,
//! and the report files and Rerun recording under the output folder.
//!
//! ```no_run
//! use rrt_control::compare::{CompareOptions, compare};
//! let registry = planners::Registry::shipped();
//! let def = rrt_control::load("oscillator", &registry)?;
//! let outcome = compare(&def, &registry, &CompareOptions::new("reports/oscillator"))?;
//! println!("{} checks failed", outcome.failed_checks().len());
//! # anyhow::Ok(())
//! ```

mod anytime;
mod checks;
mod figures;
mod gaps;
pub mod homotopy;
mod local_ref;
mod obstacle_gaps;
pub mod ompl_export;
mod pipeline;
mod pmp_free_time;
mod recording;
mod report;
mod report_anchors;
mod report_sections;
mod results;
mod showcase;
mod summary_figures;
mod unfinished;

use std::path::PathBuf;

use anyhow::Result;
use ocp::{ProblemDefinition, with_problem};
use planners::Registry;

pub use self::checks::CheckOutcome;
pub use self::local_ref::ReferenceKind;
pub use self::pmp_free_time::free_time_pmp;
pub use self::report::{CompareSummary, Versions, stop_reason_name};
pub use self::results::{ExperimentResult, GapSummary, PlannerResult, TrialRow};
use crate::experiment::PlannerSummary;
use crate::stats::Summary;
pub use reference::PontryaginReference;

/// How a comparison runs and where it writes.
#[derive(Debug, Clone)]
pub struct CompareOptions {
    /// Output directory.
    pub out_dir: PathBuf,
    /// Trials per planner in every experiment (default: each experiment's `trials`).
    pub trials: Option<u32>,
    /// Write the Rerun recording.
    pub rrd: bool,
    /// Show progress bars.
    pub progress: bool,
    /// The command that reproduces the run, quoted in the report.
    pub command: String,
    /// Wall-clock deadline and memory cap ([`crate::budget::Budget`]).
    pub budget: crate::budget::Budget,
}

impl CompareOptions {
    /// Write into `out_dir`, every experiment at its own trial count, with a recording and
    /// progress bars.
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        Self {
            out_dir: out_dir.into(),
            trials: None,
            rrd: true,
            progress: true,
            command: "rrt-control compare".into(),
            budget: crate::budget::Budget::default(),
        }
    }
}

/// What a comparison produced.
#[derive(Debug, Clone)]
pub struct CompareOutcome {
    /// Everything summary.json holds.
    pub summary: CompareSummary,
    /// Where the files are.
    pub out_dir: PathBuf,
}

impl CompareOutcome {
    /// The gap checks that fell short.
    pub fn failed_checks(&self) -> Vec<&CheckOutcome> {
        self.summary.checks.iter().filter(|c| !c.passed).collect()
    }
}

/// Writes more files into the report's staging folder from the results (the folder, the
/// experiments, every trial); returns their names.
pub type ExtraFiles<'a> =
    dyn Fn(&std::path::Path, &[ExperimentResult], &[TrialRow]) -> Result<Vec<String>> + 'a;

/// What [`compare_with`] takes beyond [`compare`]'s arguments.
#[derive(Default)]
pub struct CompareHooks<'a> {
    /// Trials already run (e.g. merged from shards), used instead of running them: per
    /// experiment of the file in its order, the records planner by planner (in the
    /// experiment's order), trial by trial.
    pub records: Option<Vec<Vec<crate::experiment::TrialRecord>>>,
    /// More files of the caller's, written into the report before it is swapped in.
    pub extra_files: Option<&'a ExtraFiles<'a>>,
}

/// Run the comparison of `def` with the planners of `registry`, writing the report files.
pub fn compare(
    def: &ProblemDefinition,
    registry: &Registry,
    options: &CompareOptions,
) -> Result<CompareOutcome> {
    compare_with(def, registry, options, &CompareHooks::default())
}

/// [`compare`] with trials run elsewhere and files of the caller's (see [`CompareHooks`]).
pub fn compare_with(
    def: &ProblemDefinition,
    registry: &Registry,
    options: &CompareOptions,
    hooks: &CompareHooks<'_>,
) -> Result<CompareOutcome> {
    crate::guard::check_trials(options.trials)?;
    crate::guard::check_comparable(def)?;
    // The output folder is checked and locked before any trial runs; the report is written
    // into a staging folder beside it and swapped in whole at the end.
    let staging = crate::output::ReportDir::prepare(&options.out_dir)?;
    let summary = with_problem!(&def.problem, p => {
        pipeline::run(def, p, registry, options, staging.path(), hooks)
    })?;
    // A stop requested from outside (crate::cancel) leaves the previous report in place.
    crate::cancel::check()?;
    staging.commit()?;
    Ok(CompareOutcome {
        summary,
        out_dir: options.out_dir.clone(),
    })
}

pub(crate) fn planner_result(
    exp: &str,
    planner: &str,
    rows: &[TrialRow],
    checkpoints: &[u64],
    reference: ReferenceKind,
) -> PlannerResult {
    let all: Vec<&TrialRow> = rows
        .iter()
        .filter(|r| r.record.planner == planner)
        .collect();
    // Every record goes to the summary (which counts the unfinished ones apart); gaps,
    // polish and anytime figures are over the finished trials only.
    let records: Vec<_> = all.iter().map(|r| r.record.clone()).collect();
    let mine: Vec<&TrialRow> = all.into_iter().filter(|r| !r.record.unfinished).collect();
    let col = |f: fn(&TrialRow) -> Option<f64>| {
        Summary::of(&mine.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
    };
    let polish = polish_summary(&mine);
    let scp_cmp = |f: fn(f64, f64) -> bool| {
        mine.iter()
            .filter(
                |r| matches!((r.ref_naive, r.record.scp_from_path), (Some(a), Some(b)) if f(a, b)),
            )
            .count()
    };
    PlannerResult {
        obstacles: results::ObstacleSummary::of(&mine),
        intervals: results::MedianIntervals::of(&mine),
        checkpoints: checkpoints
            .iter()
            .map(|&k| anytime::checkpoint(&mine, k))
            .collect(),
        polish,
        summary: PlannerSummary::of(exp, planner, &records),
        gaps: GapSummary {
            ratio_own: col(|r| r.ratio_own),
            ratio_best: col(|r| r.ratio_best),
            qp_own_unsolved: mine
                .iter()
                .filter(|r| r.record.success && r.qp_own.is_none())
                .count(),
            best_unresolved: if reference == ReferenceKind::Qp {
                mine.iter()
                    .filter(|r| r.record.success && r.qp_best.is_none())
                    .count()
            } else {
                0
            },
            zero_optimum: mine
                .iter()
                .filter(|r| r.qp_own.is_some_and(|j| j <= gaps::ZERO_OPTIMUM))
                .count(),
            reference,
            scp_same_optimum: scp_cmp(|a, b| (a - b).abs() <= 1e-6 * a.abs().max(b.abs())),
            scp_path_lower: scp_cmp(|naive, path| path < naive * (1.0 - 1e-6)),
            scp_naive_lower: scp_cmp(|naive, path| naive < path * (1.0 - 1e-6)),
            best_zero_optimum: mine
                .iter()
                .filter(|r| r.record.success && r.qp_best.is_some_and(|j| j <= gaps::ZERO_OPTIMUM))
                .count(),
        },
    }
}

/// The anytime curves of one experiment.
pub struct AnytimeFigures {
    /// Experiment name.
    pub experiment: String,
    /// Best cost against iterations, per planner.
    pub cost: Vec<anytime::Curve>,
    /// Ratio J / J*_QP(N) against iterations, per planner.
    pub ratio: Vec<anytime::Curve>,
    /// Best cost against wall time, per planner.
    pub cost_time: Vec<anytime::Curve>,
}

pub(crate) fn polish_summary(rows: &[&TrialRow]) -> Option<results::PolishSummary> {
    let polished: Vec<(&TrialRow, &crate::polish::Polished)> = rows
        .iter()
        .filter_map(|r| r.record.polished.as_ref().map(|p| (*r, p)))
        .collect();
    if polished.is_empty() {
        return None;
    }
    let mut rejections: Vec<(String, usize)> = Vec::new();
    for (_, p) in &polished {
        if let Some(why) = &p.rejected_because {
            // Group by the reason's first words, not its numbers.
            let key: String = why
                .split(|c: char| c.is_ascii_digit())
                .next()
                .unwrap_or(why)
                .trim()
                .to_string();
            match rejections.iter_mut().find(|(k, _)| *k == key) {
                Some((_, n)) => *n += 1,
                None => rejections.push((key, 1)),
            }
        }
    }
    Some(results::PolishSummary {
        polished: polished.len(),
        accepted: polished.iter().filter(|(_, p)| p.accepted).count(),
        raw_cost: Summary::of(&polished.iter().map(|(_, p)| p.raw_cost).collect::<Vec<_>>()),
        polished_cost: Summary::of(&polished.iter().map(|(_, p)| p.cost).collect::<Vec<_>>()),
        gap: Summary::of(
            &polished
                .iter()
                .filter_map(|(r, _)| r.polish_gap)
                .collect::<Vec<_>>(),
        ),
        solver: polished.first().map(|(_, p)| p.solver.to_string()),
        rejections,
    })
}

pub(crate) fn showcase_markdown(def: &ProblemDefinition, s: &results::ShowcaseRun) -> String {
    let mut md = format!(
        "# {}\n\nShowcase: experiment `{}`, trial {}, seed {}.\n\n| planner | steps | J |\n|---|---:|---:|\n",
        def.name, s.experiment, s.trial, s.seed
    );
    for p in &s.paths {
        md.push_str(&format!(
            "| {} | {} | {} |\n",
            p.planner,
            p.steps.map_or("-".into(), |v| v.to_string()),
            crate::fmt::opt(p.cost, 4)
        ));
    }
    md.push_str("\n| reference | terminal | N | J* |\n|---|---|---:|---:|\n");
    for r in &s.references {
        md.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            r.solver,
            r.terminal,
            r.steps,
            crate::fmt::opt(r.cost, 6)
        ));
    }
    md
}

/// The terminal summary: per experiment and planner, success, cost and gaps; then checks.
pub fn terminal_table(s: &CompareSummary) -> String {
    use crate::fmt::opt;
    let mut out = String::new();
    for e in &s.experiments {
        out.push_str(&format!(
            "experiment `{}` ({} trials per planner, seed {})\n",
            e.name, e.trials, e.seed
        ));
        out.push_str(&format!(
            "  {:<16} {:>17} {:>9} {:>7} {:>8} {:>13} {:>13}\n",
            "planner",
            "success (95% CI)",
            "it. mean",
            "steps",
            "J med",
            "ratio own med",
            "ratio best med"
        ));
        for p in &e.planners {
            let m = &p.summary;
            out.push_str(&format!(
                "  {:<16} {:>17} {:>9} {:>7} {:>8} {:>13} {:>13}\n",
                m.planner,
                format!(
                    "{:.1}% ({:.0}-{:.0})",
                    100.0 * m.success.rate,
                    100.0 * m.success.lower,
                    100.0 * m.success.upper
                ),
                opt(m.first_iteration.map(|v| v.mean), 1),
                opt(m.first_steps.map(|v| v.mean), 1),
                opt(m.best_cost.map(|v| v.median), 3),
                opt(p.gaps.ratio_own.map(|v| v.median), 3),
                opt(p.gaps.ratio_best.map(|v| v.median), 1),
            ));
        }
        for p in &e.planners {
            if let Some(x) = &p.polish {
                out.push_str(&format!(
                    "  {:<16} polished ({}): J med {} (raw {}), {}/{} accepted, max gap to the own-N reference {}\n",
                    p.summary.planner,
                    x.solver.as_deref().unwrap_or("-"),
                    opt(x.polished_cost.map(|v| v.median), 4),
                    opt(x.raw_cost.map(|v| v.median), 4),
                    x.accepted,
                    x.polished,
                    x.gap.map_or("-".into(), |g| format!("{:.1e}", g.max)),
                ));
            }
        }
        if let Some(p) = &e.paper {
            out.push_str(&format!(
                "  {:<16} {:>17} {:>9} {:>7} {:>8}\n",
                "(the paper)",
                p.success_rate
                    .map_or("-".into(), |r| format!("{:.0}%", 100.0 * r)),
                opt(p.iterations, 0),
                opt(p.steps, 0),
                opt(p.cost, 3)
            ));
        }
    }
    for c in &s.checks {
        out.push_str(&format!("{}\n", c.describe()));
    }
    let total = s
        .timings
        .iter()
        .find(|t| t.stage == "total")
        .map_or(0.0, |t| t.seconds);
    out.push_str(&format!("total {total:.2} s\n"));
    out
}
