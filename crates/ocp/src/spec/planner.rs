//! `[planners.NAME]` tables: which algorithm and its parameters.

use serde::{Deserialize, Serialize};

/// Which planner algorithm a configuration runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerAlgorithm {
    /// Algorithm 1 of the paper.
    Paper,
    /// Hauser & Zhou's asymptotically optimal RRT in state-cost space (`ao-rrt`).
    AoRrt,
    /// Li, Littlefield & Bekris's Stable Sparse RRT (`sst`).
    Sst,
}

impl PlannerAlgorithm {
    /// The name in problem files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::AoRrt => "ao-rrt",
            Self::Sst => "sst",
        }
    }
}

/// How `ao-rrt` ranks nodes in its cost coordinate beyond their cost so far
/// (`heuristic = ...`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RankingHeuristic {
    /// Cost so far (with a fixed horizon on a linear system, plus its cost-to-go bound).
    #[default]
    None,
    /// Free horizon, linear systems: cost so far plus the step Gramian's lower bound on the
    /// cost into the goal ball at the best path's own horizon N_best (N_best - depth steps
    /// on). A node that cannot reach the ball in those steps ranks as the best path's cost;
    /// one at depth >= N_best as its cost so far. It ranks nodes and never prunes them: it
    /// is not a bound for other horizons.
    IncumbentHorizon,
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
    /// Probability that a sample is the goal (for `ao-rrt`: the goal with a random cost).
    /// Default 0: the paper's uniform samples.
    #[serde(default)]
    pub goal_bias: f64,
    /// Controls drawn per extension; the child nearest to the sample (in the planner's
    /// metric) is kept. Default 1: the paper's single random control.
    #[serde(default = "default_controls_per_extension")]
    pub controls_per_extension: u32,
    /// Fixed horizon T (s): paths have exactly N = T / dt steps (an integer), the step count
    /// is part of the state and the goal counts only at depth N. Default: free horizon.
    #[serde(default)]
    pub fixed_horizon: Option<f64>,
    /// Weight w_t (per second) of time in the nearest-neighbour metric (x, w_t t) of a fixed
    /// horizon. Default 1.
    #[serde(default)]
    pub time_weight: Option<f64>,
    /// Goal connection (linear systems only): after each new node, try the exact
    /// minimum-energy control sequence of at most this many steps from it into the goal ball
    /// (a steering function, not random controls); it is kept if it is within the control
    /// and state bounds and beats the best path. Default: off.
    #[serde(default)]
    pub goal_connection: Option<u32>,
    /// How `ao-rrt` ranks nodes: `"none"` (default) or `"incumbent-horizon"` (free horizon,
    /// linear systems; see [`RankingHeuristic`]).
    #[serde(default)]
    pub heuristic: RankingHeuristic,
    /// Parameters of `ao-rrt` (`[planners.NAME.ao_rrt]`); only with `algorithm = "ao-rrt"`.
    #[serde(default)]
    pub ao_rrt: Option<AoRrtSpec>,
    /// Parameters of `sst` (`[planners.NAME.sst]`); only with `algorithm = "sst"`.
    #[serde(default)]
    pub sst: Option<SstSpec>,
}

impl PlannerSpec {
    /// The `ao_rrt` table, or its defaults when absent.
    pub fn ao_rrt_or_default(&self) -> AoRrtSpec {
        self.ao_rrt.unwrap_or_default()
    }

    /// The `sst` table, or its defaults when absent.
    pub fn sst_or_default(&self) -> SstSpec {
        self.sst.unwrap_or_default()
    }

    /// The defaults of the `ao_rrt` table.
    pub fn default_ao_rrt() -> AoRrtSpec {
        AoRrtSpec::default()
    }

    /// The defaults of the `sst` table.
    pub fn default_sst() -> SstSpec {
        SstSpec::default()
    }
}

/// `[planners.NAME.ao_rrt]`: AO-RRT's metric on (x, w_c c) and its cost samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AoRrtSpec {
    /// Weight w_c of the accumulated cost in the metric (x, w_c c). Default
    /// [`AoRrtSpec::DEFAULT_COST_WEIGHT`].
    #[serde(default = "default_ao_cost_weight")]
    pub cost_weight: f64,
    /// Before the first solution, cost samples are uniform in [0, c_max]. Default: none,
    /// the paper's behaviour (nearest node on x alone until a first solution).
    #[serde(default)]
    pub c_max: Option<f64>,
}

impl AoRrtSpec {
    /// Default `cost_weight` (tuned on the oscillator, crates/reference/examples/anytime_gap.rs:
    /// costs of order 1 against a state box of width 4; larger weights find longer, cheaper
    /// paths).
    pub const DEFAULT_COST_WEIGHT: f64 = 3.0;
}

impl Default for AoRrtSpec {
    fn default() -> Self {
        Self {
            cost_weight: AoRrtSpec::DEFAULT_COST_WEIGHT,
            c_max: None,
        }
    }
}

/// `[planners.NAME.sst]`: SST's selection and pruning radii and its propagation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SstSpec {
    /// delta_bn: among active nodes within this distance of the sample the cheapest is
    /// extended (else the nearest). Default [`SstSpec::DEFAULT_SELECTION_RADIUS`].
    #[serde(default = "default_sst_selection_radius")]
    pub selection_radius: f64,
    /// delta_s: radius of the witnesses; each keeps only its cheapest node. Default
    /// [`SstSpec::DEFAULT_PRUNING_RADIUS`].
    #[serde(default = "default_sst_pruning_radius")]
    pub pruning_radius: f64,
    /// A random control is held for 1..=max_steps steps of dt. Default 1.
    #[serde(default = "default_sst_max_steps")]
    pub max_steps: u32,
    /// Weight w_c of the accumulated cost in the metric (x, w_c c); default none (x alone).
    #[serde(default)]
    pub cost_weight: Option<f64>,
}

impl SstSpec {
    /// Default `selection_radius` (tuned on the oscillator with its state box of width 4, see
    /// crates/reference/examples/anytime_gap.rs).
    pub const DEFAULT_SELECTION_RADIUS: f64 = 0.5;
    /// Default `pruning_radius`.
    pub const DEFAULT_PRUNING_RADIUS: f64 = 0.05;
    /// Default `max_steps`.
    pub const DEFAULT_MAX_STEPS: u32 = 1;
}

impl Default for SstSpec {
    fn default() -> Self {
        Self {
            selection_radius: SstSpec::DEFAULT_SELECTION_RADIUS,
            pruning_radius: SstSpec::DEFAULT_PRUNING_RADIUS,
            max_steps: SstSpec::DEFAULT_MAX_STEPS,
            cost_weight: None,
        }
    }
}

fn default_prob_contr() -> f64 {
    0.5
}

fn default_controls_per_extension() -> u32 {
    1
}

fn default_ao_cost_weight() -> f64 {
    AoRrtSpec::DEFAULT_COST_WEIGHT
}

fn default_sst_selection_radius() -> f64 {
    SstSpec::DEFAULT_SELECTION_RADIUS
}

fn default_sst_pruning_radius() -> f64 {
    SstSpec::DEFAULT_PRUNING_RADIUS
}

fn default_sst_max_steps() -> u32 {
    SstSpec::DEFAULT_MAX_STEPS
}
