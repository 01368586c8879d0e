//! The comparison's results: what report.md, trials.csv, summary.json and the terminal show.

use serde::Serialize;

use crate::experiment::{PlannerSummary, TrialRecord};
use crate::stats::{MedianInterval, Summary, median_ci95};

/// One trial with its gaps to the references.
#[derive(Debug, Clone, Serialize)]
pub struct TrialRow {
    /// The planner's outcome.
    pub record: TrialRecord,
    /// J*_QP at the path's own N steps, same start, goal ball and bounds.
    pub qp_own: Option<f64>,
    /// Status of that QP (when one was solved).
    pub qp_own_status: Option<String>,
    /// J_tree / J*_QP(N own).
    pub ratio_own: Option<f64>,
    /// Status of the best-horizon search (`not_converged`: not proven within its budget).
    pub best_horizon_status: Option<String>,
    /// The best horizon N* <= max_iter from the same start.
    pub best_horizon_steps: Option<usize>,
    /// J*_QP(N*).
    pub qp_best: Option<f64>,
    /// J_tree / J*_QP(N*).
    pub ratio_best: Option<f64>,
    /// The own-horizon optimum from the naive start alone (the QP, or SCP from zero controls).
    pub ref_naive: Option<f64>,
    /// The anytime curve: every improvement with its own-horizon optimum and ratio.
    pub anytime: Vec<AnytimePoint>,
    /// |J_polished - J*_QP(N)| / J*_QP(N), for polished planners.
    pub polish_gap: Option<f64>,
    /// Among obstacles: the bracket, relaxation, class and re-check of the trial.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<super::obstacle_gaps::ObstacleColumns>,
}

impl TrialRow {
    /// A trial with no reference solved (every gap empty).
    pub fn without_references(record: TrialRecord) -> Self {
        Self {
            record,
            qp_own: None,
            qp_own_status: None,
            ratio_own: None,
            best_horizon_status: None,
            best_horizon_steps: None,
            qp_best: None,
            ratio_best: None,
            ref_naive: None,
            anytime: Vec::new(),
            polish_gap: None,
            obstacles: None,
        }
    }
}

/// One improvement of a trial's best cost, with its gap.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct AnytimePoint {
    /// 1-based iteration.
    pub iteration: usize,
    /// Wall time since the start of the plan (s).
    pub seconds: f64,
    /// The new best cost.
    pub cost: f64,
    /// Its steps N.
    pub steps: usize,
    /// How many of its last steps are a goal connection (exact steering, not random
    /// controls); 0 without `goal_connection`.
    pub connected_steps: usize,
    /// J*_QP(N) from the same start.
    pub qp_own: Option<f64>,
    /// cost / J*_QP(N).
    pub ratio_own: Option<f64>,
}

/// Gap statistics of one planner in one experiment.
#[derive(Debug, Clone, Serialize)]
pub struct GapSummary {
    /// Ratio at the path's own horizon, over successful trials.
    pub ratio_own: Option<Summary>,
    /// Ratio against the best horizon.
    pub ratio_best: Option<Summary>,
    /// Successful trials whose own-horizon QP was not solved (should be 0: the tree path is
    /// itself feasible for it).
    pub qp_own_unsolved: usize,
    /// Successful trials whose best horizon was not resolved within the search budget.
    pub best_unresolved: usize,
    /// Successful trials whose own-horizon optimum is zero to solver precision (the free
    /// motion reaches the goal ball in N steps), so no ratio is formed.
    pub zero_optimum: usize,
    /// Successful trials whose best-horizon optimum is zero to solver precision.
    pub best_zero_optimum: usize,
    /// The own-horizon reference solver: `qp` (a global optimum, a lower bound) or `scp`
    /// (the better of two local optima: from a naive start and from the path).
    pub reference: super::ReferenceKind,
    /// SCP only: trials where both warm starts solved and reached the same optimum (within
    /// 1e-6 relative), where the path's was lower, and where the naive one was lower.
    pub scp_same_optimum: usize,
    /// See `scp_same_optimum`.
    pub scp_path_lower: usize,
    /// See `scp_same_optimum`.
    pub scp_naive_lower: usize,
}

/// What polishing did for one planner in one experiment.
#[derive(Debug, Clone, Serialize)]
pub struct PolishSummary {
    /// Successful trials whose path was polished.
    pub polished: usize,
    /// Of those, how many polished paths were feasible and cheaper, and replaced the raw one.
    pub accepted: usize,
    /// Raw best cost before polishing.
    pub raw_cost: Option<Summary>,
    /// Cost after polishing.
    pub polished_cost: Option<Summary>,
    /// |J_polished - J*_QP(N)| / J*_QP(N).
    pub gap: Option<Summary>,
    /// Solver used (`qp` or `scp`).
    pub solver: Option<String>,
    /// Why polishing was rejected, per distinct reason, with counts.
    pub rejections: Vec<(String, usize)>,
}

/// One planner in one experiment.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerResult {
    /// Success, iterations, steps, cost.
    pub summary: PlannerSummary,
    /// Gaps to the QP reference.
    pub gaps: GapSummary,
    /// Best cost, N and ratio at the experiment's checkpoints (and at any check's
    /// `at_iteration`).
    pub checkpoints: Vec<super::anytime::Checkpoint>,
    /// Raw against polished cost, for planners with `polish = true`.
    pub polish: Option<PolishSummary>,
    /// Medians with their 95% bootstrap intervals.
    pub intervals: MedianIntervals,
    /// Among obstacles: brackets, classes and re-checks (absent without obstacles).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<ObstacleSummary>,
}

/// One planner's figures among obstacles, over its finished successful trials.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ObstacleSummary {
    /// Trials whose own-N global reference is certified optimal.
    pub certified: usize,
    /// Trials whose bracket stayed open at the node or time limit.
    pub gap_open: usize,
    /// Nonlinear systems: trials with a best-known (SCP among the obstacles) reference.
    pub best_known: usize,
    /// Nonlinear systems: trials whose SCP run gave no usable path.
    pub not_found: usize,
    /// Trials whose own N was proven infeasible among the obstacles (cannot happen for a
    /// collision-free path; counted to show it).
    pub infeasible: usize,
    /// J_tree / lower bound.
    pub ratio_lower: Option<Summary>,
    /// Widest (cost - lower bound) / cost.
    pub max_bracket: Option<f64>,
    /// J*(N) / relaxation(N): how much the obstacles raise the optimum at the trial's N.
    pub obstacle_cost: Option<Summary>,
    /// Local trap(N) / J*(N): the local optimum from the relaxation's class against the
    /// global one.
    pub local_trap: Option<Summary>,
    /// The local trap's classes against the optimum's and how often, and how many trials'
    /// local method got stuck (no local optimum at their N).
    pub local_trap_classes: Vec<(String, usize)>,
    /// Trials whose local method got stuck.
    pub local_trap_stuck: usize,
    /// Trials with a class (a path and a global reference path).
    pub classified: usize,
    /// Of those, in the optimum's class.
    pub optimal_class: usize,
    /// optimal_class / classified.
    pub optimal_class_share: Option<f64>,
    /// The classes met and how often, e.g. ("same", 40), ("wall:+1", 10).
    pub classes: Vec<(String, usize)>,
    /// Deepest penetration of any path at 16 times its checked instants.
    pub max_penetration: Option<f64>,
    /// The same for the global references' paths at these trials' N.
    pub max_reference_penetration: Option<f64>,
}

impl ObstacleSummary {
    /// The summary of `rows` (one planner, finished trials); `None` without obstacles.
    pub fn of(rows: &[&TrialRow]) -> Option<Self> {
        let cols: Vec<(&TrialRow, &super::obstacle_gaps::ObstacleColumns)> = rows
            .iter()
            .filter(|r| r.record.success)
            .filter_map(|r| r.obstacles.as_ref().map(|o| (*r, o)))
            .collect();
        if rows.iter().all(|r| r.obstacles.is_none()) {
            return None;
        }
        let status = |s: &str| {
            cols.iter()
                .filter(|(_, o)| o.global_status.as_deref() == Some(s))
                .count()
        };
        let of = |v: Vec<f64>| Summary::of(&v);
        let classified = cols.iter().filter(|(_, o)| o.class.is_some()).count();
        let optimal_class = cols
            .iter()
            .filter(|(_, o)| o.optimal_class == Some(true))
            .count();
        let classes = class_counts(cols.iter().filter_map(|(_, o)| o.class.as_deref()));
        let local_trap_classes = class_counts(
            cols.iter()
                .filter_map(|(_, o)| o.local_trap_class.as_deref()),
        );
        Some(Self {
            local_trap_classes,
            local_trap_stuck: cols
                .iter()
                .filter(|(_, o)| o.relaxation.is_some() && o.local_trap.is_none())
                .count(),
            certified: status("optimal"),
            gap_open: status("gap_open"),
            best_known: status("best_known"),
            not_found: status("not_found"),
            infeasible: status("infeasible"),
            ratio_lower: of(cols.iter().filter_map(|(_, o)| o.ratio_lower).collect()),
            max_bracket: cols.iter().filter_map(|(_, o)| o.bracket).reduce(f64::max),
            obstacle_cost: of(cols
                .iter()
                .filter_map(|(r, o)| match (r.qp_own, o.relaxation) {
                    (Some(j), Some(q)) if q > super::gaps::ZERO_OPTIMUM => Some(j / q),
                    _ => None,
                })
                .collect()),
            local_trap: of(cols
                .iter()
                .filter_map(|(r, o)| match (r.qp_own, o.local_trap) {
                    (Some(j), Some(l)) if j > super::gaps::ZERO_OPTIMUM => Some(l / j),
                    _ => None,
                })
                .collect()),
            classified,
            optimal_class,
            optimal_class_share: (classified > 0).then(|| optimal_class as f64 / classified as f64),
            classes,
            max_penetration: cols
                .iter()
                .filter_map(|(_, o)| o.penetration)
                .reduce(f64::max),
            max_reference_penetration: cols
                .iter()
                .filter_map(|(_, o)| o.reference_penetration)
                .reduce(f64::max),
        })
    }
}

/// Medians over the successful trials of one planner in one experiment, each with its 95%
/// percentile-bootstrap interval ([`crate::stats::median_ci95`]: 2000 resamples, fixed seed).
/// Only numbers that a rerun with the same seeds reproduces (no wall times).
#[derive(Debug, Clone, Default, Serialize)]
pub struct MedianIntervals {
    /// Iteration of the first solution.
    pub first_iteration: Option<MedianInterval>,
    /// Steps N of the first solution.
    pub first_steps: Option<MedianInterval>,
    /// Cost of the first solution.
    pub first_cost: Option<MedianInterval>,
    /// Final best cost (raw).
    pub best_cost: Option<MedianInterval>,
    /// Final cost after polishing (polished planners).
    pub polished_cost: Option<MedianInterval>,
    /// Ratio at the path's own N.
    pub ratio_own: Option<MedianInterval>,
    /// Ratio at the best horizon.
    pub ratio_best: Option<MedianInterval>,
    /// Ratio of the polished path at its own N (polished planners).
    pub polished_ratio_own: Option<MedianInterval>,
    /// Ratio of the polished path at the best horizon (polished planners).
    pub polished_ratio_best: Option<MedianInterval>,
    /// Quartiles and extremes of `polished_ratio_own`.
    pub polished_ratio_own_summary: Option<Summary>,
    /// Quartiles and extremes of `polished_ratio_best`.
    pub polished_ratio_best_summary: Option<Summary>,
}

impl MedianIntervals {
    /// The intervals of `rows` (one planner's trials in one experiment).
    pub fn of(rows: &[&TrialRow]) -> Self {
        let values = |f: &dyn Fn(&TrialRow) -> Option<f64>| {
            rows.iter().filter_map(|r| f(r)).collect::<Vec<_>>()
        };
        let col = |f: &dyn Fn(&TrialRow) -> Option<f64>| median_ci95(&values(f));
        let polished = |r: &TrialRow| r.record.polished.as_ref().map(|p| p.cost);
        let ratio = |j: Option<f64>, star: Option<f64>| {
            j.zip(star.filter(|s| *s > super::gaps::ZERO_OPTIMUM))
                .map(|(j, s)| j / s)
        };
        Self {
            first_iteration: col(&|r| r.record.first_iteration.map(|k| k as f64)),
            first_steps: col(&|r| r.record.first_steps.map(|k| k as f64)),
            first_cost: col(&|r| r.record.first_cost),
            best_cost: col(&|r| r.record.best_cost),
            polished_cost: col(&polished),
            ratio_own: col(&|r| r.ratio_own),
            ratio_best: col(&|r| r.ratio_best),
            polished_ratio_own: col(&|r| ratio(polished(r), r.qp_own)),
            polished_ratio_best: col(&|r| ratio(polished(r), r.qp_best)),
            polished_ratio_own_summary: Summary::of(&values(&|r| ratio(polished(r), r.qp_own))),
            polished_ratio_best_summary: Summary::of(&values(&|r| ratio(polished(r), r.qp_best))),
        }
    }
}

/// One experiment.
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentResult {
    /// Its name.
    pub name: String,
    /// What it measures.
    pub description: Option<String>,
    /// `x0` or `uniform`.
    pub starts: String,
    /// Trials per planner.
    pub trials: u32,
    /// Experiment seed.
    pub seed: u64,
    /// The paper's figures, when it reports some.
    pub paper: Option<ocp::spec::PaperFigures>,
    /// From x0 with a fixed horizon: the references at that horizon (QP or SCP, Pontryagin).
    pub fixed_horizon_references: Vec<ReferenceValue>,
    /// One entry per planner.
    pub planners: Vec<PlannerResult>,
}

/// A reference solve shown in the report.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceValue {
    /// `pmp` or `qp`.
    pub solver: String,
    /// `exact` or `ball`.
    pub terminal: String,
    /// Steps N (QP) or N dt = T (Pontryagin).
    pub steps: usize,
    /// Horizon T = N dt.
    pub horizon: f64,
    /// Outcome.
    pub status: String,
    /// J*.
    pub cost: Option<f64>,
    /// max |u|.
    pub max_abs_control: Option<f64>,
    /// Solve time (s).
    pub solve_seconds: f64,
}

/// One planner's path in the showcase.
#[derive(Debug, Clone, Serialize)]
pub struct ShowcasePath {
    /// Planner name.
    pub planner: String,
    /// Steps of its best path.
    pub steps: Option<usize>,
    /// Cost of its best path.
    pub cost: Option<f64>,
    /// 1-based iteration of its first solution.
    pub first_iteration: Option<usize>,
    /// Nodes in its final tree.
    pub tree_nodes: usize,
}

/// The run shown in the figures and the recording.
#[derive(Debug, Clone, Serialize)]
pub struct ShowcaseRun {
    /// Experiment it comes from.
    pub experiment: String,
    /// Trial index.
    pub trial: u64,
    /// Planner seed.
    pub seed: u64,
    /// Start state.
    pub start: Vec<f64>,
    /// Each planner's path.
    pub paths: Vec<ShowcasePath>,
    /// References at the first planner's horizon, and the best horizon.
    pub references: Vec<ReferenceValue>,
}

/// Time spent in one stage.
#[derive(Debug, Clone, Serialize)]
pub struct StageTime {
    /// Stage name.
    pub stage: String,
    /// Seconds of wall time.
    pub seconds: f64,
}

/// How many times each class occurs, most frequent first (ties by name).
fn class_counts<'a>(classes: impl Iterator<Item = &'a str>) -> Vec<(String, usize)> {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for c in classes {
        match counts.iter_mut().find(|(n, _)| n == c) {
            Some(e) => e.1 += 1,
            None => counts.push((c.to_string(), 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    counts
}
