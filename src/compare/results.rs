//! The comparison's results: what report.md, trials.csv, summary.json and the terminal show.

use serde::Serialize;

use crate::experiment::{PlannerSummary, TrialRecord};
use crate::stats::Summary;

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
