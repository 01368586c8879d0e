//! The TOML problem file, as written by users (see `problems/oscillator.toml`).
//!
//! Every table denies unknown keys. [`crate::load_problem`] turns a [`ProblemFile`] into a
//! validated, typed problem.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::integrator::IntegratorKind;

/// A whole problem file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    /// Short name (defaults to the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// One-line description.
    #[serde(default)]
    pub description: Option<String>,
    /// Assumptions the file makes where its source is silent: key -> why.
    #[serde(default)]
    pub assumptions: BTreeMap<String, String>,
    /// The dynamical system and its parameters.
    pub system: SystemSpec,
    /// Start, goal, bounds, time step and horizon.
    pub problem: ProblemSection,
    /// The one-step integrator.
    #[serde(default)]
    pub integrator: IntegratorKind,
    /// Planner configurations by name.
    #[serde(default)]
    pub planners: BTreeMap<String, PlannerSpec>,
    /// Experiment configurations by name.
    #[serde(default)]
    pub experiments: BTreeMap<String, ExperimentSpec>,
    /// Gap checks that `compare --check` enforces.
    #[serde(default)]
    pub checks: Vec<CheckSpec>,
}

/// A measured quantity of one planner in one experiment that a check bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckMetric {
    /// Fraction of trials that reached the goal.
    SuccessRate,
    /// Median of J_tree / J*_QP(N) at each path's own N steps.
    MedianRatioOwn,
    /// Smallest such ratio (the lower-bound invariant: must stay >= 1 up to integration error).
    MinRatioOwn,
    /// Largest such ratio.
    MaxRatioOwn,
    /// Median of J_tree / J*_QP at the best horizon N <= max_iter.
    MedianRatioBest,
    /// Median cost of the first solution.
    MedianFirstCost,
    /// Median cost of the best solution.
    MedianBestCost,
    /// Mean iterations to the first solution.
    MeanFirstIteration,
}

impl CheckMetric {
    /// The name used in problem files and reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::SuccessRate => "success_rate",
            Self::MedianRatioOwn => "median_ratio_own",
            Self::MinRatioOwn => "min_ratio_own",
            Self::MaxRatioOwn => "max_ratio_own",
            Self::MedianRatioBest => "median_ratio_best",
            Self::MedianFirstCost => "median_first_cost",
            Self::MedianBestCost => "median_best_cost",
            Self::MeanFirstIteration => "mean_first_iteration",
        }
    }
}

/// A `[[checks]]` entry: `metric` of `planner` in `experiment` must lie in [min, max].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckSpec {
    /// Experiment name.
    pub experiment: String,
    /// Planner configuration name.
    pub planner: String,
    /// What is measured.
    pub metric: CheckMetric,
    /// Smallest allowed value.
    #[serde(default)]
    pub min: Option<f64>,
    /// Largest allowed value.
    #[serde(default)]
    pub max: Option<f64>,
    /// Why the bound is what it is.
    #[serde(default)]
    pub reason: Option<String>,
}

/// The `[system]` table: `kind` and the system's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SystemSpec {
    /// x'' + omega^2 x = u.
    Oscillator {
        /// Angular frequency (>= 0; 0 is the double integrator).
        omega: f64,
    },
}

/// The `[problem]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSection {
    /// Start state.
    pub x0: Vec<f64>,
    /// Goal state.
    pub goal: Vec<f64>,
    /// Radius of the goal ball (Euclidean, on x).
    pub goal_tol: f64,
    /// Lower corner of the state box.
    pub state_min: Vec<f64>,
    /// Upper corner of the state box.
    pub state_max: Vec<f64>,
    /// Lower control bounds.
    pub u_min: Vec<f64>,
    /// Upper control bounds.
    pub u_max: Vec<f64>,
    /// Integration step (s).
    pub dt: f64,
    /// Time budget T_max (s); the paper's planner runs floor(t_max / dt) iterations.
    pub t_max: f64,
    /// Weights r of the control-energy cost 1/2 Σ r_i u_i^2 (default all 1).
    #[serde(default)]
    pub cost_weights: Option<Vec<f64>>,
}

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
}

fn default_prob_contr() -> f64 {
    0.5
}

/// How an experiment picks its start states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartsSpec {
    /// Every trial starts at the problem's x0 (the seeds differ).
    X0,
    /// Each trial starts at a state drawn uniformly from the state box, outside the goal ball.
    Uniform,
}

/// Figures the paper reports for an experiment, printed beside ours.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperFigures {
    /// Number of runs in the paper.
    #[serde(default)]
    pub trials: Option<u32>,
    /// Success rate (0..1).
    #[serde(default)]
    pub success_rate: Option<f64>,
    /// Iterations to the first solution (mean over successes, or the single run's).
    #[serde(default)]
    pub iterations: Option<f64>,
    /// Steps of the solution path.
    #[serde(default)]
    pub steps: Option<f64>,
    /// Cost J of the solution.
    #[serde(default)]
    pub cost: Option<f64>,
}

/// A named experiment (`[experiments.NAME]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// One line saying what it measures.
    #[serde(default)]
    pub description: Option<String>,
    /// Where trials start.
    pub starts: StartsSpec,
    /// Default number of trials.
    pub trials: u32,
    /// Experiment seed; trial k's seed derives from it and k.
    #[serde(default)]
    pub seed: u64,
    /// Planner configurations to run (default: all in the file).
    #[serde(default)]
    pub planners: Option<Vec<String>>,
    /// The paper's figures for this experiment.
    #[serde(default)]
    pub paper: Option<PaperFigures>,
}
