//! `[experiments.NAME]` tables and `[[checks]]` entries.

use serde::{Deserialize, Serialize};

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
    /// Iteration counts at which the report tabulates each planner's best cost, its N and
    /// its ratio (the anytime table), e.g. `[1000, 10000, 100000]`. Empty: no table.
    #[serde(default)]
    pub checkpoints: Vec<u64>,
    /// Other tools' figures on the same setting, printed beside ours in the anytime table.
    #[serde(default)]
    pub peers: Vec<PeerFigures>,
    /// Show this experiment's first successful trial in the figures and the recording
    /// (default: the first experiment starting at x0).
    #[serde(default)]
    pub showcase: bool,
}

/// A published or measured figure of another planner (`[[experiments.NAME.peers]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeerFigures {
    /// Who and what, e.g. "OMPL 1.5.2 SST, energy objective".
    pub planner: String,
    /// The iteration count the figures are at.
    pub at_iteration: u64,
    /// Median J_path / J*_QP(N) at the path's own N.
    #[serde(default)]
    pub ratio: Option<f64>,
    /// Median cost J.
    #[serde(default)]
    pub cost: Option<f64>,
    /// Typical N of the paths.
    #[serde(default)]
    pub steps: Option<f64>,
    /// Where the figure comes from.
    #[serde(default)]
    pub source: Option<String>,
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
    /// Largest relative gap |J_polished - J*_QP(N)| / J*_QP(N) of a polished planner.
    MaxPolishGap,
    /// Median cost after polishing.
    MedianPolishedCost,
    /// Among obstacles: the share of successful trials whose path is in the optimum's
    /// homotopy class.
    OptimalClassShare,
    /// Among obstacles: the deepest penetration into an obstacle of any trial's path at 16
    /// times its checked instants.
    MaxPenetration,
    /// Among obstacles: the deepest penetration of any trial's own-N global reference path at
    /// 16 times its checked instants (the certified optimum cuts corners between checks too).
    MaxReferencePenetration,
    /// Among obstacles: the widest relative bracket (cost - lower bound) / cost of the global
    /// reference at a trial's own N (0 when every one is certified).
    MaxBracket,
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
            Self::MaxPolishGap => "max_polish_gap",
            Self::MedianPolishedCost => "median_polished_cost",
            Self::OptimalClassShare => "optimal_class_share",
            Self::MaxPenetration => "max_penetration",
            Self::MaxReferencePenetration => "max_reference_penetration",
            Self::MaxBracket => "max_bracket",
        }
    }

    /// Whether the metric can be read at an earlier iteration (`at_iteration`) from each
    /// trial's anytime history.
    pub fn has_anytime_value(&self) -> bool {
        matches!(
            self,
            Self::SuccessRate
                | Self::MedianRatioOwn
                | Self::MinRatioOwn
                | Self::MaxRatioOwn
                | Self::MedianBestCost
        )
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
    /// Measure the best solution found by this iteration instead of at the end (for
    /// success_rate, median/min/max_ratio_own and median_best_cost).
    #[serde(default)]
    pub at_iteration: Option<u64>,
    /// Why the bound is what it is.
    #[serde(default)]
    pub reason: Option<String>,
}
