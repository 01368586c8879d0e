//! The settings of the shipped planners (`paper`, `ao-rrt`, `sst`, `krrt-star`,
//! `kfmt-star`): one type, deserialised
//! from a problem file's `[planners.NAME]` table (less the keys of
//! [`crate::registry::PlannerEntry`]: `algorithm`, `polish` and the termination keys) or
//! built in code, and validated once by [`PlannerSettings::validate`]. The rules that need
//! the problem (a whole number of steps, an integer control, a linear system) are checked
//! when a planner is built (`Core::new` (search.rs)).

use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::sampler::ProbSchedule;

/// Which shipped algorithm a planner runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerAlgorithm {
    /// Algorithm 1 of the paper.
    Paper,
    /// Hauser & Zhou's asymptotically optimal RRT in state-cost space (`ao-rrt`).
    AoRrt,
    /// Li, Littlefield & Bekris's Stable Sparse RRT (`sst`).
    Sst,
    /// Kinodynamic RRT* with exact ZOH steering, linear systems (`krrt-star`).
    KrrtStar,
    /// Kinodynamic FMT* with exact ZOH steering, linear systems (`kfmt-star`).
    KfmtStar,
}

impl PlannerAlgorithm {
    /// Every shipped algorithm.
    pub const ALL: [Self; 5] = [
        Self::Paper,
        Self::AoRrt,
        Self::Sst,
        Self::KrrtStar,
        Self::KfmtStar,
    ];

    /// The name in problem files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::AoRrt => "ao-rrt",
            Self::Sst => "sst",
            Self::KrrtStar => "krrt-star",
            Self::KfmtStar => "kfmt-star",
        }
    }

    /// Whether it grows its tree by exact steering (`krrt-star`, `kfmt-star`) rather than
    /// random controls.
    pub fn steers(self) -> bool {
        matches!(self, Self::KrrtStar | Self::KfmtStar)
    }

    /// The algorithm a problem file names, if it is a shipped one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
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

/// Nearest-neighbour index. Both answer with the lowest node index among the nearest, so
/// they grow the same tree; the k-d tree is faster.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NearestKind {
    /// The paper's linear scan.
    Linear,
    /// A k-d tree.
    #[default]
    KdTree,
}

/// The coarse-to-fine schedule proposed in the paper: p ramps linearly from `p_start` to
/// `p_end` as the tree grows to `ramp_nodes` nodes, then stays at `p_end`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleSettings {
    /// p with a one-node tree.
    pub p_start: f64,
    /// p from `ramp_nodes` nodes on.
    pub p_end: f64,
    /// Tree size at which p reaches `p_end` (default: the run's `max_iter`).
    #[serde(default)]
    pub ramp_nodes: Option<u64>,
}

/// `ao_rrt = { ... }`: AO-RRT's metric on (x, w_c c) and its cost samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AoRrtParams {
    /// Weight w_c of the accumulated cost in the metric (x, w_c c). Default
    /// [`AoRrtParams::DEFAULT_COST_WEIGHT`].
    #[serde(default = "AoRrtParams::default_cost_weight")]
    pub cost_weight: f64,
    /// Before the first solution, cost samples are uniform in [0, c_max]. Default: none,
    /// the paper's behaviour (nearest node on x alone until a first solution).
    #[serde(default)]
    pub c_max: Option<f64>,
    /// With `heuristic = "incumbent-horizon"`: the ranking (and so the index) is renewed
    /// when the best path's N or cost has changed by more than this fraction since the last
    /// renewal; 0 renews it at every improvement. Default
    /// [`AoRrtParams::DEFAULT_RERANK_TOLERANCE`].
    #[serde(default = "AoRrtParams::default_rerank_tolerance")]
    pub rerank_tolerance: f64,
}

impl AoRrtParams {
    /// Default `rerank_tolerance`.
    pub const DEFAULT_RERANK_TOLERANCE: f64 = 0.05;

    fn default_rerank_tolerance() -> f64 {
        Self::DEFAULT_RERANK_TOLERANCE
    }

    /// Default `cost_weight` (tuned on the oscillator, crates/reference/examples/anytime_gap.rs:
    /// costs of order 1 against a state box of width 4; larger weights find longer, cheaper
    /// paths).
    pub const DEFAULT_COST_WEIGHT: f64 = 3.0;

    fn default_cost_weight() -> f64 {
        Self::DEFAULT_COST_WEIGHT
    }
}

impl Default for AoRrtParams {
    fn default() -> Self {
        Self {
            cost_weight: Self::DEFAULT_COST_WEIGHT,
            c_max: None,
            rerank_tolerance: Self::DEFAULT_RERANK_TOLERANCE,
        }
    }
}

/// `sst = { ... }`: SST's selection and pruning radii and its propagation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SstParams {
    /// delta_bn: among active nodes within this distance of the sample the cheapest is
    /// extended (else the nearest). Default [`SstParams::DEFAULT_SELECTION_RADIUS`].
    #[serde(default = "SstParams::default_selection_radius")]
    pub selection_radius: f64,
    /// delta_s: radius of the witnesses; each keeps only its cheapest node. Default
    /// [`SstParams::DEFAULT_PRUNING_RADIUS`].
    #[serde(default = "SstParams::default_pruning_radius")]
    pub pruning_radius: f64,
    /// A random control is held for 1..=max_steps steps of dt. Default 1.
    #[serde(default = "SstParams::default_max_steps")]
    pub max_steps: u32,
    /// Weight w_c of the accumulated cost in the metric (x, w_c c); default none (x alone).
    #[serde(default)]
    pub cost_weight: Option<f64>,
}

impl SstParams {
    /// Default `selection_radius` (tuned on the oscillator with its state box of width 4, see
    /// crates/reference/examples/anytime_gap.rs).
    pub const DEFAULT_SELECTION_RADIUS: f64 = 0.5;
    /// Default `pruning_radius`.
    pub const DEFAULT_PRUNING_RADIUS: f64 = 0.05;
    /// Default `max_steps`.
    pub const DEFAULT_MAX_STEPS: u32 = 1;

    fn default_selection_radius() -> f64 {
        Self::DEFAULT_SELECTION_RADIUS
    }
    fn default_pruning_radius() -> f64 {
        Self::DEFAULT_PRUNING_RADIUS
    }
    fn default_max_steps() -> u32 {
        Self::DEFAULT_MAX_STEPS
    }
}

impl Default for SstParams {
    fn default() -> Self {
        Self {
            selection_radius: Self::DEFAULT_SELECTION_RADIUS,
            pruning_radius: Self::DEFAULT_PRUNING_RADIUS,
            max_steps: Self::DEFAULT_MAX_STEPS,
            cost_weight: None,
        }
    }
}

/// `steering = { ... }`: the exact steering and near sets of `krrt-star` and `kfmt-star`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringParams {
    /// Most ZOH steps of one edge (and of a goal connection): steering picks the N in
    /// 1..=max_steps of least rho N dt + energy. Default [`SteeringParams::DEFAULT_MAX_STEPS`].
    #[serde(default = "SteeringParams::default_max_steps")]
    pub max_steps: u32,
    /// k of the near rule k_n = ceil(k ln n): the k_n nearest nodes (Euclidean in x) are the
    /// candidates of choose-parent and rewire (of FMT*'s neighbourhoods), each priced by its
    /// exact steering cost. Default [`SteeringParams::DEFAULT_K`].
    #[serde(default = "SteeringParams::default_k")]
    pub k: f64,
    /// Instead of k nearest: the nodes within r_n = radius (ln n / n)^(1/NX) (Euclidean in
    /// x). Default: none (k nearest).
    #[serde(default)]
    pub radius: Option<f64>,
    /// `kfmt-star` only: the number n of state samples of its batch. Default
    /// [`SteeringParams::DEFAULT_SAMPLES`].
    #[serde(default)]
    pub samples: Option<u32>,
    /// The time weight rho of the steering cost when the problem's cost is energy alone
    /// (`time_weight = 0` in the file, where the free-time problem has no minimiser):
    /// required then, refused otherwise (the file's rho is the steering's).
    #[serde(default)]
    pub time_weight: Option<f64>,
    /// What "near" means for choose-parent, rewire and FMT*'s neighbourhoods: Euclidean in x
    /// (default) or the steering cost itself ([`NearRule::CostToGo`]).
    #[serde(default)]
    pub near: NearRule,
    /// Probability in [0, 1) that a state sample is drawn near the best path once there is
    /// one (see [`PATH_BIAS_SCALES`]), else uniform: `krrt-star`'s samples, and the batches
    /// after the first of `kfmt-star`. Default 0: every sample uniform.
    #[serde(default)]
    pub path_bias: Option<f64>,
    /// `kfmt-star` only: the number of batches of `samples` states. After the first, each
    /// batch adds `samples` states (informed: only those through which a path can still
    /// beat the best; a share `path_bias` near the best path) and runs the wave afresh over
    /// every state so far. Default 1: FMT*'s single batch.
    #[serde(default)]
    pub batches: Option<u32>,
}

/// The near rule of `steering.near`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NearRule {
    /// The k_n nearest states in Euclidean x (or those within `steering.radius`); the exact
    /// steering cost then prices each.
    #[default]
    Euclidean,
    /// The k_n states cheapest to steer to (choose-parent, FMT*'s candidate parents) or from
    /// (rewire, FMT*'s wave) by the steering cost with the control bounds ignored, as Webb &
    /// van den Berg's cost-to-go ball: found through the box that bounds each N's reach
    /// ellipsoid in a k-d tree, then the exact cost.
    CostToGo,
}

/// A path-biased sample (`steering.path_bias`) is a knot of the best path (uniform among
/// them, the root excluded) moved by a uniform offset in a box of half-widths s times the
/// state box's extent, with s log-uniform in [`PATH_BIAS_SCALES`]: local refinement at
/// every scale from a millimetre-like to a tenth of the box, no scale to tune.
pub const PATH_BIAS_SCALES: (f64, f64) = (1e-3, 1e-1);

/// Most batches of `kfmt-star`.
pub const MAX_FMT_BATCHES: u32 = 1000;

impl SteeringParams {
    /// Default `max_steps`.
    pub const DEFAULT_MAX_STEPS: u32 = 40;
    /// Default `k` (above Karaman & Frazzoli's k-nearest threshold e (1 + 1/d) for d <= 4).
    pub const DEFAULT_K: f64 = 6.0;
    /// Default `samples`.
    pub const DEFAULT_SAMPLES: u32 = 1000;

    fn default_max_steps() -> u32 {
        Self::DEFAULT_MAX_STEPS
    }
    fn default_k() -> f64 {
        Self::DEFAULT_K
    }

    /// `samples`, or its default.
    pub fn samples(&self) -> u32 {
        self.samples.unwrap_or(Self::DEFAULT_SAMPLES)
    }

    /// `batches`, or 1.
    pub fn batches(&self) -> u32 {
        self.batches.unwrap_or(1)
    }

    /// `path_bias`, or 0.
    pub fn path_bias(&self) -> f64 {
        self.path_bias.unwrap_or(0.0)
    }
}

impl Default for SteeringParams {
    fn default() -> Self {
        Self {
            max_steps: Self::DEFAULT_MAX_STEPS,
            k: Self::DEFAULT_K,
            radius: None,
            samples: None,
            time_weight: None,
            near: NearRule::Euclidean,
            path_bias: None,
            batches: None,
        }
    }
}

/// Most samples of a `kfmt-star` batch.
pub const MAX_FMT_SAMPLES: u32 = 1_000_000;

/// Most steps of one steered edge.
pub const MAX_EDGE_STEPS: u32 = 1000;

/// Default weight of time (per second) in the metric of a fixed horizon.
pub const DEFAULT_TIME_WEIGHT: f64 = 1.0;

/// Most steps `sst.max_steps` may hold one control for.
pub const MAX_SST_STEPS: u32 = 1000;

/// Most steps a goal connection may take.
pub const MAX_GOAL_CONNECTION: u32 = 1000;

/// Most random controls drawn per extension.
pub const MAX_CONTROLS_PER_EXTENSION: u32 = 10_000;

/// The settings of a shipped planner (`[planners.NAME]` less `algorithm`, `polish` and the
/// termination keys). Every key has a default; [`PlannerSettings::default`] is the paper's
/// Algorithm 1 with p = 0.5 and a k-d tree.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerSettings {
    /// Probability of a continuous control sample (the pseudocode's `prob_contr`).
    pub prob_contr: f64,
    /// Coarse-to-fine schedule of p; overrides `prob_contr` when present.
    pub schedule: Option<ScheduleSettings>,
    /// Nearest-neighbour index (both give the same tree).
    pub nearest: NearestKind,
    /// Probability that a sample is the goal (for `ao-rrt`: the goal with a random cost).
    /// Default 0: the paper's uniform samples.
    pub goal_bias: f64,
    /// Controls drawn per extension; the child nearest to the sample (in the planner's
    /// metric) is kept. Default 1: the paper's single random control.
    pub controls_per_extension: u32,
    /// Fixed horizon T (s): paths have exactly N = T / dt steps (an integer), the step count
    /// is part of the state and the goal counts only at depth N. Default: free horizon.
    pub fixed_horizon: Option<f64>,
    /// Weight w_t (per second) of time in the nearest-neighbour metric (x, w_t t) of a fixed
    /// horizon. Default [`DEFAULT_TIME_WEIGHT`]; only with `fixed_horizon`.
    pub time_weight: Option<f64>,
    /// Goal connection (linear systems only): after each new node, try the exact
    /// minimum-energy control sequence of at most this many steps (1..=
    /// [`MAX_GOAL_CONNECTION`]) from it into the goal ball (a steering function, not random
    /// controls); it is kept if it is within the control and state bounds and beats the best
    /// path. Default: off.
    pub goal_connection: Option<u32>,
    /// How `ao-rrt` ranks nodes (see [`RankingHeuristic`]).
    pub heuristic: RankingHeuristic,
    /// Parameters of `ao-rrt`; only with that algorithm.
    pub ao_rrt: Option<AoRrtParams>,
    /// Parameters of `sst`; only with that algorithm.
    pub sst: Option<SstParams>,
    /// Steering and near sets of `krrt-star` and `kfmt-star`; only with those.
    pub steering: Option<SteeringParams>,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            prob_contr: 0.5,
            schedule: None,
            nearest: NearestKind::KdTree,
            goal_bias: 0.0,
            controls_per_extension: 1,
            fixed_horizon: None,
            time_weight: None,
            goal_connection: None,
            heuristic: RankingHeuristic::None,
            ao_rrt: None,
            sst: None,
            steering: None,
        }
    }
}

impl PlannerSettings {
    /// The same settings with another nearest-neighbour index.
    pub fn with_nearest(self, nearest: NearestKind) -> Self {
        Self { nearest, ..self }
    }

    /// `ao_rrt`, or its defaults.
    pub fn ao_rrt_params(&self) -> AoRrtParams {
        self.ao_rrt.unwrap_or_default()
    }

    /// `sst`, or its defaults.
    pub fn sst_params(&self) -> SstParams {
        self.sst.unwrap_or_default()
    }

    /// `steering`, or its defaults.
    pub fn steering_params(&self) -> SteeringParams {
        self.steering.unwrap_or_default()
    }

    /// The weight of time in a fixed horizon's metric.
    pub fn time_weight(&self) -> f64 {
        self.time_weight.unwrap_or(DEFAULT_TIME_WEIGHT)
    }

    /// The schedule of p; a ramp without `ramp_nodes` ends at `max_iter` nodes.
    pub fn schedule(&self, max_iter: usize) -> ProbSchedule {
        match self.schedule {
            None => ProbSchedule::Constant(self.prob_contr),
            Some(s) => ProbSchedule::Linear {
                p_start: s.p_start,
                p_end: s.p_end,
                ramp_nodes: s
                    .ramp_nodes
                    .map_or(max_iter, |r| usize::try_from(r).unwrap_or(usize::MAX)),
            },
        }
    }

    /// The smallest p the schedule takes (whether integer controls are drawn).
    pub fn min_p(&self) -> f64 {
        self.schedule(usize::MAX).min_p()
    }

    /// Check every value that does not depend on the problem, for `algorithm`: probabilities
    /// in [0, 1], at least one control per extension, finite non-negative weights and radii,
    /// a positive horizon, the limits, and the tables and keys that belong to one algorithm.
    pub fn validate(&self, algorithm: PlannerAlgorithm) -> Result<(), PlanError> {
        let invalid =
            |field: &'static str, reason: String| Err(PlanError::InvalidConfig { field, reason });
        self.schedule(usize::MAX).validate()?;
        if self.schedule.is_some_and(|s| s.ramp_nodes == Some(0)) {
            return invalid("schedule.ramp_nodes", "must be at least 1".into());
        }
        if !(0.0..=1.0).contains(&self.goal_bias) {
            return invalid(
                "goal_bias",
                format!("must be a probability in [0, 1] (got {})", self.goal_bias),
            );
        }
        if !(1..=MAX_CONTROLS_PER_EXTENSION).contains(&self.controls_per_extension) {
            return invalid(
                "controls_per_extension",
                format!(
                    "must be in 1..={MAX_CONTROLS_PER_EXTENSION} (got {})",
                    self.controls_per_extension
                ),
            );
        }
        if let Some(t) = self.fixed_horizon
            && !(t.is_finite() && t > 0.0)
        {
            return invalid(
                "fixed_horizon",
                format!("must be a finite time > 0 s (got {t})"),
            );
        }
        if self.time_weight.is_some() && self.fixed_horizon.is_none() {
            return invalid(
                "time_weight",
                "applies only with fixed_horizon (time is part of the state only then)".into(),
            );
        }
        let ao = self.ao_rrt_params();
        let sst = self.sst_params();
        let weights = [
            ("time_weight", self.time_weight),
            ("ao_rrt.cost_weight", Some(ao.cost_weight)),
            ("sst.selection_radius", Some(sst.selection_radius)),
            ("sst.pruning_radius", Some(sst.pruning_radius)),
            ("sst.cost_weight", sst.cost_weight),
        ];
        for (field, v) in weights {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return invalid(field, format!("must be finite and >= 0 (got {v})"));
            }
        }
        if let Some(c) = ao.c_max
            && !(c.is_finite() && c > 0.0)
        {
            return invalid("ao_rrt.c_max", format!("must be finite and > 0 (got {c})"));
        }
        if !(0.0..1.0).contains(&ao.rerank_tolerance) {
            return invalid(
                "ao_rrt.rerank_tolerance",
                format!("must be in [0, 1) (got {})", ao.rerank_tolerance),
            );
        }
        if !(1..=MAX_SST_STEPS).contains(&sst.max_steps) {
            return invalid(
                "sst.max_steps",
                format!("must be in 1..={MAX_SST_STEPS} (got {})", sst.max_steps),
            );
        }
        if let Some(m) = self.goal_connection
            && !(1..=MAX_GOAL_CONNECTION).contains(&m)
        {
            return invalid(
                "goal_connection",
                format!("must be in 1..={MAX_GOAL_CONNECTION} steps (got {m})"),
            );
        }
        self.validate_for(algorithm)
    }

    /// The keys and tables that belong to one algorithm.
    fn validate_for(&self, algorithm: PlannerAlgorithm) -> Result<(), PlanError> {
        let invalid =
            |field: &'static str, reason: String| Err(PlanError::InvalidConfig { field, reason });
        let wrong = |field: &'static str, owner: PlannerAlgorithm| {
            invalid(
                field,
                format!(
                    "is the parameter table of algorithm \"{}\", but this planner's algorithm is \
                     \"{}\"",
                    owner.name(),
                    algorithm.name()
                ),
            )
        };
        if self.ao_rrt.is_some() && algorithm != PlannerAlgorithm::AoRrt {
            return wrong("ao_rrt", PlannerAlgorithm::AoRrt);
        }
        if self.sst.is_some() && algorithm != PlannerAlgorithm::Sst {
            return wrong("sst", PlannerAlgorithm::Sst);
        }
        if algorithm.steers() {
            return self.validate_steering(algorithm);
        }
        if self.steering.is_some() {
            return invalid(
                "steering",
                format!(
                    "is the parameter table of algorithms \"krrt-star\" and \"kfmt-star\", but \
                     this planner's algorithm is \"{}\"",
                    algorithm.name()
                ),
            );
        }
        if self.heuristic != RankingHeuristic::None {
            if algorithm != PlannerAlgorithm::AoRrt {
                return invalid(
                    "heuristic",
                    format!(
                        "applies to algorithm \"ao-rrt\" (its cost coordinate carries the \
                         ranking), not \"{}\"",
                        algorithm.name()
                    ),
                );
            }
            if self.fixed_horizon.is_some() {
                return invalid(
                    "heuristic",
                    "applies to a free horizon; with fixed_horizon the cost-to-go bound at T \
                     already ranks nodes"
                        .into(),
                );
            }
        }
        Ok(())
    }

    /// The keys of `krrt-star` and `kfmt-star`: the `steering` table's ranges, and none of
    /// the keys of the random-control planners (which they do not read).
    fn validate_steering(&self, algorithm: PlannerAlgorithm) -> Result<(), PlanError> {
        let invalid =
            |field: &'static str, reason: String| Err(PlanError::InvalidConfig { field, reason });
        let d = PlannerSettings::default();
        let foreign = [
            ("prob_contr", self.prob_contr != d.prob_contr),
            ("schedule", self.schedule.is_some()),
            (
                "controls_per_extension",
                self.controls_per_extension != d.controls_per_extension,
            ),
            ("fixed_horizon", self.fixed_horizon.is_some()),
            ("time_weight", self.time_weight.is_some()),
            ("goal_connection", self.goal_connection.is_some()),
            ("heuristic", self.heuristic != d.heuristic),
            (
                "goal_bias",
                algorithm == PlannerAlgorithm::KfmtStar && self.goal_bias != 0.0,
            ),
        ];
        if let Some((field, _)) = foreign.iter().find(|(_, set)| *set) {
            return invalid(
                field,
                format!(
                    "does not apply to \"{}\": it grows its tree by exact steering (the \
                     steering table sets its edges{}), not by random controls",
                    algorithm.name(),
                    if *field == "goal_bias" {
                        "; its batch holds the goal state already"
                    } else {
                        ""
                    }
                ),
            );
        }
        let p = self.steering_params();
        if !(1..=MAX_EDGE_STEPS).contains(&p.max_steps) {
            return invalid(
                "steering.max_steps",
                format!(
                    "must be in 1..={MAX_EDGE_STEPS} steps (got {})",
                    p.max_steps
                ),
            );
        }
        if !(p.k.is_finite() && p.k > 0.0 && p.k <= 1e6) {
            return invalid(
                "steering.k",
                format!("must be finite, > 0 and <= 1e6 (got {})", p.k),
            );
        }
        if let Some(r) = p.radius
            && !(r.is_finite() && r > 0.0)
        {
            return invalid(
                "steering.radius",
                format!("must be finite and > 0 (got {r})"),
            );
        }
        if let Some(n) = p.samples {
            if algorithm != PlannerAlgorithm::KfmtStar {
                return invalid(
                    "steering.samples",
                    format!(
                        "is the batch size of \"kfmt-star\"; \"{}\" samples one state per \
                         iteration (max_iter)",
                        algorithm.name()
                    ),
                );
            }
            if !(1..=MAX_FMT_SAMPLES).contains(&n) {
                return invalid(
                    "steering.samples",
                    format!("must be in 1..={MAX_FMT_SAMPLES} (got {n})"),
                );
            }
        }
        if let Some(rho) = p.time_weight
            && !(rho.is_finite() && rho > 0.0)
        {
            return invalid(
                "steering.time_weight",
                format!("must be finite and > 0 (got {rho})"),
            );
        }
        if p.near == NearRule::CostToGo && p.radius.is_some() {
            return invalid(
                "steering.radius",
                "is a Euclidean radius: with near = \"cost-to-go\" the near set is the k_n \
                 states cheapest by the steering cost (set k)"
                    .into(),
            );
        }
        if let Some(b) = p.path_bias
            && !(b.is_finite() && (0.0..1.0).contains(&b))
        {
            return invalid(
                "steering.path_bias",
                format!(
                    "must be in [0, 1) (got {b}): some samples must stay uniform, or the \
                     search never leaves the best path's neighbourhood"
                ),
            );
        }
        if let Some(b) = p.batches {
            if algorithm != PlannerAlgorithm::KfmtStar {
                return invalid(
                    "steering.batches",
                    format!(
                        "is the number of batches of \"kfmt-star\"; \"{}\" samples one state \
                         per iteration (max_iter)",
                        algorithm.name()
                    ),
                );
            }
            if !(1..=MAX_FMT_BATCHES).contains(&b) {
                return invalid(
                    "steering.batches",
                    format!("must be in 1..={MAX_FMT_BATCHES} (got {b})"),
                );
            }
            if u64::from(b) * u64::from(p.samples()) > u64::from(MAX_FMT_SAMPLES) {
                return invalid(
                    "steering.batches",
                    format!(
                        "{b} batches of {} samples exceed the {MAX_FMT_SAMPLES} states \
                         kfmt-star holds",
                        p.samples()
                    ),
                );
            }
        }
        if algorithm == PlannerAlgorithm::KfmtStar && p.path_bias() > 0.0 && p.batches() == 1 {
            return invalid(
                "steering.path_bias",
                "biases the batches after the first toward the best path, and \
                 steering.batches is 1 (FMT*'s single batch is drawn before any path exists)"
                    .into(),
            );
        }
        Ok(())
    }

    /// N = T / dt of a fixed horizon (`None` for a free horizon); an error unless T is a
    /// whole number of steps of `dt` (within 1e-9 relative).
    pub fn horizon_steps(&self, dt: f64) -> Result<Option<u32>, PlanError> {
        let Some(t) = self.fixed_horizon else {
            return Ok(None);
        };
        let n = t / dt;
        let r = n.round();
        if !(r >= 1.0 && (n - r).abs() <= 1e-9 * n.abs() && r < f64::from(u32::MAX)) {
            return Err(PlanError::InvalidConfig {
                field: "fixed_horizon",
                reason: format!(
                    "must be a whole number of steps of problem.dt = {dt} (got {t} s = {n} \
                     steps)"
                ),
            });
        }
        // A path of N steps is checked against a QP of N steps (ocp's limit on the
        // references), and the cost-to-go tables of a linear system hold N entries.
        if r > ocp::limits::MAX_QP_HORIZON_STEPS as f64 {
            return Err(PlanError::InvalidConfig {
                field: "fixed_horizon",
                reason: format!(
                    "{t} s is {r} steps of problem.dt = {dt}, beyond the limit of {} steps \
                     (ocp::limits::MAX_QP_HORIZON_STEPS: the references solve a QP of N steps)",
                    ocp::limits::MAX_QP_HORIZON_STEPS
                ),
            });
        }
        Ok(Some(r as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(s: PlannerSettings, a: PlannerAlgorithm) -> &'static str {
        match s.validate(a) {
            Err(PlanError::InvalidConfig { field, .. }) => field,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn defaults_are_the_papers_and_valid_for_every_algorithm() {
        let s = PlannerSettings::default();
        assert_eq!(s.schedule(1000), ProbSchedule::Constant(0.5));
        assert_eq!(s.nearest, NearestKind::KdTree);
        for a in PlannerAlgorithm::ALL {
            assert!(s.validate(a).is_ok(), "{a:?}");
            assert_eq!(PlannerAlgorithm::from_name(a.name()), Some(a));
        }
        assert_eq!(PlannerAlgorithm::from_name("rrt*"), None);
    }

    #[test]
    fn ramp_defaults_to_max_iter() {
        let s = PlannerSettings {
            schedule: Some(ScheduleSettings {
                p_start: 0.1,
                p_end: 0.9,
                ramp_nodes: None,
            }),
            ..PlannerSettings::default()
        };
        assert_eq!(
            s.schedule(400),
            ProbSchedule::Linear {
                p_start: 0.1,
                p_end: 0.9,
                ramp_nodes: 400
            }
        );
        assert_eq!(s.min_p(), 0.1);
    }

    #[test]
    fn every_bad_value_names_its_key() {
        use PlannerAlgorithm::{AoRrt, Paper, Sst};
        let ok = PlannerSettings::default();
        let with = |f: fn(&mut PlannerSettings)| {
            let mut s = ok;
            f(&mut s);
            s
        };
        assert_eq!(field(with(|s| s.goal_bias = -0.1), Paper), "goal_bias");
        assert_eq!(field(with(|s| s.prob_contr = 1.5), Paper), "prob_contr");
        assert_eq!(
            field(with(|s| s.controls_per_extension = 0), Paper),
            "controls_per_extension"
        );
        assert_eq!(
            field(with(|s| s.fixed_horizon = Some(0.0)), Paper),
            "fixed_horizon"
        );
        assert_eq!(
            field(with(|s| s.time_weight = Some(1.0)), Paper),
            "time_weight"
        );
        assert_eq!(
            field(
                with(|s| {
                    s.fixed_horizon = Some(1.0);
                    s.time_weight = Some(f64::NAN);
                }),
                Paper
            ),
            "time_weight"
        );
        assert_eq!(
            field(with(|s| s.goal_connection = Some(0)), Paper),
            "goal_connection"
        );
        assert_eq!(
            field(with(|s| s.goal_connection = Some(1001)), Paper),
            "goal_connection"
        );
        assert_eq!(
            field(with(|s| s.sst = Some(SstParams::default())), Paper),
            "sst"
        );
        assert_eq!(
            field(with(|s| s.ao_rrt = Some(AoRrtParams::default())), Sst),
            "ao_rrt"
        );
        let sst = |f: fn(&mut SstParams)| {
            let mut p = SstParams::default();
            f(&mut p);
            PlannerSettings { sst: Some(p), ..ok }
        };
        assert_eq!(
            field(sst(|p| p.pruning_radius = -1.0), Sst),
            "sst.pruning_radius"
        );
        assert_eq!(field(sst(|p| p.max_steps = 0), Sst), "sst.max_steps");
        let ao = PlannerSettings {
            ao_rrt: Some(AoRrtParams {
                c_max: Some(0.0),
                ..AoRrtParams::default()
            }),
            ..ok
        };
        assert_eq!(field(ao, AoRrt), "ao_rrt.c_max");
        let ih = PlannerSettings {
            heuristic: RankingHeuristic::IncumbentHorizon,
            ..ok
        };
        assert!(ih.validate(AoRrt).is_ok());
        assert_eq!(field(ih, Sst), "heuristic");
        let ih_fixed = PlannerSettings {
            fixed_horizon: Some(1.8),
            ..ih
        };
        assert_eq!(field(ih_fixed, AoRrt), "heuristic");
    }

    #[test]
    fn kinodynamic_settings_name_their_key() {
        use PlannerAlgorithm::{KfmtStar, KrrtStar, Sst};
        let with = |f: fn(&mut SteeringParams)| {
            let mut p = SteeringParams::default();
            f(&mut p);
            PlannerSettings {
                steering: Some(p),
                ..PlannerSettings::default()
            }
        };
        assert!(with(|_| {}).validate(KrrtStar).is_ok());
        assert!(with(|p| p.samples = Some(5000)).validate(KfmtStar).is_ok());
        assert_eq!(
            field(with(|p| p.radius = Some(0.0)), KrrtStar),
            "steering.radius"
        );
        assert_eq!(
            field(with(|p| p.radius = Some(-1.0)), KfmtStar),
            "steering.radius"
        );
        assert_eq!(field(with(|p| p.k = 0.0), KrrtStar), "steering.k");
        assert_eq!(field(with(|p| p.k = -3.0), KfmtStar), "steering.k");
        assert_eq!(field(with(|p| p.k = f64::NAN), KrrtStar), "steering.k");
        assert_eq!(
            field(with(|p| p.max_steps = 0), KrrtStar),
            "steering.max_steps"
        );
        assert_eq!(
            field(with(|p| p.max_steps = 1001), KrrtStar),
            "steering.max_steps"
        );
        assert_eq!(
            field(with(|p| p.samples = Some(MAX_FMT_SAMPLES + 1)), KfmtStar),
            "steering.samples"
        );
        assert_eq!(
            field(with(|p| p.samples = Some(0)), KfmtStar),
            "steering.samples"
        );
        assert_eq!(
            field(with(|p| p.samples = Some(10)), KrrtStar),
            "steering.samples"
        );
        assert_eq!(
            field(with(|p| p.time_weight = Some(0.0)), KrrtStar),
            "steering.time_weight"
        );
        // Cost-to-go near sets, path bias and batches.
        assert!(
            with(|p| p.near = NearRule::CostToGo)
                .validate(KfmtStar)
                .is_ok()
        );
        assert!(with(|p| p.path_bias = Some(0.5)).validate(KrrtStar).is_ok());
        let batched = |p: &mut SteeringParams| {
            p.batches = Some(4);
            p.path_bias = Some(0.5);
        };
        assert!(with(batched).validate(KfmtStar).is_ok());
        assert_eq!(
            field(
                with(|p| {
                    p.near = NearRule::CostToGo;
                    p.radius = Some(1.0);
                }),
                KrrtStar
            ),
            "steering.radius"
        );
        for bad in [1.0, -0.1, f64::NAN] {
            let s = PlannerSettings {
                steering: Some(SteeringParams {
                    path_bias: Some(bad),
                    ..SteeringParams::default()
                }),
                ..PlannerSettings::default()
            };
            assert_eq!(field(s, KrrtStar), "steering.path_bias");
        }
        assert_eq!(
            field(with(|p| p.path_bias = Some(0.5)), KfmtStar),
            "steering.path_bias",
            "one batch is drawn before any path"
        );
        assert_eq!(
            field(with(|p| p.batches = Some(2)), KrrtStar),
            "steering.batches"
        );
        assert_eq!(
            field(with(|p| p.batches = Some(0)), KfmtStar),
            "steering.batches"
        );
        assert_eq!(
            field(with(|p| p.batches = Some(MAX_FMT_BATCHES + 1)), KfmtStar),
            "steering.batches"
        );
        assert_eq!(
            field(
                with(|p| {
                    p.batches = Some(100);
                    p.samples = Some(20_000);
                }),
                KfmtStar
            ),
            "steering.batches"
        );
        // The keys of the random-control planners are refused, and the table elsewhere.
        let random = PlannerSettings {
            prob_contr: 1.0,
            ..PlannerSettings::default()
        };
        assert_eq!(field(random, KrrtStar), "prob_contr");
        let connected = PlannerSettings {
            goal_connection: Some(10),
            ..PlannerSettings::default()
        };
        assert_eq!(field(connected, KfmtStar), "goal_connection");
        let biased = PlannerSettings {
            goal_bias: 0.1,
            ..PlannerSettings::default()
        };
        assert!(biased.validate(KrrtStar).is_ok());
        assert_eq!(field(biased, KfmtStar), "goal_bias");
        assert_eq!(field(with(|_| {}), Sst), "steering");
    }

    #[test]
    fn horizon_must_be_whole_steps() {
        let fixed = |t| PlannerSettings {
            fixed_horizon: Some(t),
            ..PlannerSettings::default()
        };
        assert_eq!(fixed(1.8).horizon_steps(0.1), Ok(Some(18)));
        assert_eq!(PlannerSettings::default().horizon_steps(0.1), Ok(None));
        assert!(fixed(1.85).horizon_steps(0.1).is_err());
        assert!(fixed(0.01).horizon_steps(0.1).is_err());
        // 10^4 s at dt = 0.1 is 10^5 steps, the references' limit; 10^5 s is refused.
        assert_eq!(fixed(1e4).horizon_steps(0.1), Ok(Some(100_000)));
        let e = fixed(1e5).horizon_steps(0.1).unwrap_err().to_string();
        assert!(e.contains("MAX_QP_HORIZON_STEPS"), "{e}");
    }
}
