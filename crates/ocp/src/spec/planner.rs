//! `[planners.NAME]` tables: which algorithm and its parameters.

use serde::{Deserialize, Serialize};

/// Which planner algorithm a configuration runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerAlgorithm {
    /// Algorithm 1 of the paper.
    Paper,
}

/// Nearest-neighbour index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NearestKind {
    /// The paper's linear scan.
    Linear,
    /// A k-d tree (kiddo); gives the same tree as `linear`.
    #[default]
    KdTree,
}

/// The coarse-to-fine schedule proposed in the paper: p ramps linearly from `p_start` to
/// `p_end` as the tree grows to `ramp_nodes` nodes, then stays at `p_end`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleSpec {
    /// p with a one-node tree.
    pub p_start: f64,
    /// p from `ramp_nodes` nodes on.
    pub p_end: f64,
    /// Tree size at which p reaches `p_end` (default: max_iter).
    #[serde(default)]
    pub ramp_nodes: Option<u64>,
}

/// A named planner configuration (`[planners.NAME]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// The algorithm.
    pub algorithm: PlannerAlgorithm,
    /// Probability of a continuous control sample (the pseudocode's `prob_contr`).
    #[serde(default = "default_prob_contr")]
    pub prob_contr: f64,
    /// Coarse-to-fine schedule of p; overrides `prob_contr` when present.
    #[serde(default)]
    pub schedule: Option<ScheduleSpec>,
    /// Nearest-neighbour index.
    #[serde(default)]
    pub nearest: NearestKind,
    /// Stop at the first solution instead of running all iterations.
    #[serde(default)]
    pub stop_at_first: bool,
    /// Iteration budget; default floor(t_max / dt) as in the paper.
    #[serde(default)]
    pub max_iter: Option<u64>,
    /// After planning, polish the best path: keep its horizon N and solve the local
    /// optimal-control problem from it (the QP for linear systems, SCP otherwise). The raw
    /// and the polished cost are both reported.
    #[serde(default)]
    pub polish: bool,
}

fn default_prob_contr() -> f64 {
    0.5
}
