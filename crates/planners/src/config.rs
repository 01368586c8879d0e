//! Planner settings, built from a problem file's `[planners.NAME]` table or in code, and
//! validated before planning starts.

use ocp::spec::{NearestKind, PlannerAlgorithm, PlannerSpec, RankingHeuristic};
use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::sampler::ProbSchedule;

/// How a planner runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlannerConfig {
    /// The algorithm.
    pub algorithm: PlannerAlgorithm,
    /// Probability of a continuous control, fixed or growing with the tree.
    pub schedule: ProbSchedule,
    /// Nearest-neighbour index (both give the same tree).
    pub nearest: NearestKind,
    /// Stop at the first path into the goal ball.
    pub stop_at_first: bool,
    /// Iteration budget (the paper: floor(t_max / dt)).
    pub max_iter: usize,
    /// Stop once the tree has this many nodes (not in the paper; for benchmarks and budgets).
    pub max_nodes: Option<usize>,
    /// Probability that a sample is the goal (0: the paper's uniform samples).
    pub goal_bias: f64,
    /// Controls drawn per extension, the child nearest to the sample kept (1: the paper).
    pub controls_per_extension: u32,
    /// Fixed horizon T (s): paths of exactly N = T / dt steps (`None`: free horizon).
    pub fixed_horizon: Option<f64>,
    /// Weight w_t (per second) of time in the metric (x, w_t t) of a fixed horizon.
    pub time_weight: f64,
    /// Goal connection: most steps of the exact minimum-energy connection into the goal
    /// ball tried from each new node (linear systems; 0: off, the random controls alone).
    pub goal_connection: u32,
    /// How `ao-rrt` ranks nodes in its cost coordinate (free horizon, linear systems).
    pub heuristic: RankingHeuristic,
    /// Parameters of `ao-rrt` (ignored by the other algorithms).
    pub ao_rrt: AoRrtParams,
    /// Parameters of `sst` (ignored by the other algorithms).
    pub sst: SstParams,
}

/// AO-RRT's parameters (`[planners.NAME.ao_rrt]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AoRrtParams {
    /// Weight w_c of the accumulated cost in the metric (x, w_c c).
    pub cost_weight: f64,
    /// Cost samples before the first solution are uniform in [0, c_max]; `None`: nearest on
    /// x alone until the first solution (the paper's behaviour).
    pub c_max: Option<f64>,
}

impl Default for AoRrtParams {
    fn default() -> Self {
        let s = PlannerSpec::default_ao_rrt();
        Self {
            cost_weight: s.cost_weight,
            c_max: s.c_max,
        }
    }
}

/// SST's parameters (`[planners.NAME.sst]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SstParams {
    /// delta_bn: the cheapest active node within this distance of the sample is extended.
    pub selection_radius: f64,
    /// delta_s: witness radius; each witness keeps only its cheapest node.
    pub pruning_radius: f64,
    /// A random control is held for 1..=max_steps steps of dt.
    pub max_steps: u32,
    /// Weight w_c of the cost in the metric (x, w_c c); `None`: x alone.
    pub cost_weight: Option<f64>,
}

impl Default for SstParams {
    fn default() -> Self {
        let s = PlannerSpec::default_sst();
        Self {
            selection_radius: s.selection_radius,
            pruning_radius: s.pruning_radius,
            max_steps: s.max_steps,
            cost_weight: s.cost_weight,
        }
    }
}

/// Default weight of time (per second) in the metric of a fixed horizon.
pub const DEFAULT_TIME_WEIGHT: f64 = 1.0;

/// Most steps `sst.max_steps` may hold one control for.
pub const MAX_SST_STEPS: u32 = 1000;

/// Most steps a goal connection may take.
pub const MAX_GOAL_CONNECTION: u32 = 1000;

impl PlannerConfig {
    /// The paper's settings: Algorithm 1, p = 0.5, all `max_iter` iterations, k-d tree.
    pub fn paper(max_iter: usize) -> Self {
        Self {
            algorithm: PlannerAlgorithm::Paper,
            schedule: ProbSchedule::Constant(0.5),
            nearest: NearestKind::KdTree,
            stop_at_first: false,
            max_iter,
            max_nodes: None,
            goal_bias: 0.0,
            controls_per_extension: 1,
            fixed_horizon: None,
            time_weight: DEFAULT_TIME_WEIGHT,
            goal_connection: 0,
            heuristic: RankingHeuristic::None,
            ao_rrt: AoRrtParams::default(),
            sst: SstParams::default(),
        }
    }

    /// AO-RRT with its default parameters and the paper's p = 0.5.
    pub fn ao_rrt(max_iter: usize) -> Self {
        Self {
            algorithm: PlannerAlgorithm::AoRrt,
            ..Self::paper(max_iter)
        }
    }

    /// SST with its default parameters and the paper's p = 0.5.
    pub fn sst(max_iter: usize) -> Self {
        Self {
            algorithm: PlannerAlgorithm::Sst,
            ..Self::paper(max_iter)
        }
    }

    /// The configuration a problem file describes; `default_max_iter` (the problem's
    /// floor(t_max / dt)) applies unless the spec sets `max_iter`, and is the default
    /// `ramp_nodes` of a schedule.
    pub fn from_spec(spec: &PlannerSpec, default_max_iter: usize) -> Self {
        let max_iter = spec.max_iter.map_or(default_max_iter, |m| {
            usize::try_from(m).unwrap_or(usize::MAX)
        });
        let schedule = match spec.schedule {
            None => ProbSchedule::Constant(spec.prob_contr),
            Some(s) => ProbSchedule::Linear {
                p_start: s.p_start,
                p_end: s.p_end,
                ramp_nodes: s
                    .ramp_nodes
                    .map_or(max_iter, |r| usize::try_from(r).unwrap_or(usize::MAX)),
            },
        };
        Self {
            algorithm: spec.algorithm,
            schedule,
            nearest: spec.nearest,
            stop_at_first: spec.stop_at_first,
            max_iter,
            max_nodes: None,
            goal_bias: spec.goal_bias,
            controls_per_extension: spec.controls_per_extension,
            fixed_horizon: spec.fixed_horizon,
            time_weight: spec.time_weight.unwrap_or(DEFAULT_TIME_WEIGHT),
            goal_connection: spec.goal_connection.unwrap_or(0),
            heuristic: spec.heuristic,
            ao_rrt: {
                let a = spec.ao_rrt_or_default();
                AoRrtParams {
                    cost_weight: a.cost_weight,
                    c_max: a.c_max,
                }
            },
            sst: {
                let s = spec.sst_or_default();
                SstParams {
                    selection_radius: s.selection_radius,
                    pruning_radius: s.pruning_radius,
                    max_steps: s.max_steps,
                    cost_weight: s.cost_weight,
                }
            },
        }
    }

    /// The same config with another nearest-neighbour index.
    pub fn with_nearest(self, nearest: NearestKind) -> Self {
        Self { nearest, ..self }
    }

    /// Check ranges: probabilities in [0, 1], at least one iteration, `max_nodes` >= 1,
    /// at least one control per extension, finite non-negative weights and radii, a positive
    /// horizon (whether it is a whole number of steps is checked by [`Self::horizon_steps`]).
    pub fn validate(&self) -> Result<(), PlanError> {
        let invalid =
            |field: &'static str, reason: String| PlanError::InvalidConfig { field, reason };
        if !(0.0..=1.0).contains(&self.goal_bias) {
            return Err(invalid(
                "goal_bias",
                format!("must be a probability in [0, 1] (got {})", self.goal_bias),
            ));
        }
        if self.controls_per_extension == 0 {
            return Err(invalid(
                "controls_per_extension",
                "must be at least 1".into(),
            ));
        }
        if let Some(t) = self.fixed_horizon
            && !(t.is_finite() && t > 0.0)
        {
            return Err(invalid(
                "fixed_horizon",
                format!("must be a finite time > 0 s (got {t})"),
            ));
        }
        let weights = [
            ("time_weight", Some(self.time_weight)),
            ("ao_rrt.cost_weight", Some(self.ao_rrt.cost_weight)),
            ("sst.selection_radius", Some(self.sst.selection_radius)),
            ("sst.pruning_radius", Some(self.sst.pruning_radius)),
            ("sst.cost_weight", self.sst.cost_weight),
        ];
        for (field, v) in weights {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(invalid(field, format!("must be finite and >= 0 (got {v})")));
            }
        }
        if let Some(c) = self.ao_rrt.c_max
            && !(c.is_finite() && c > 0.0)
        {
            return Err(invalid(
                "ao_rrt.c_max",
                format!("must be finite and > 0 (got {c})"),
            ));
        }
        if !(1..=MAX_SST_STEPS).contains(&self.sst.max_steps) {
            return Err(invalid(
                "sst.max_steps",
                format!(
                    "must be in 1..={MAX_SST_STEPS} (got {})",
                    self.sst.max_steps
                ),
            ));
        }
        if self.goal_connection > MAX_GOAL_CONNECTION {
            return Err(invalid(
                "goal_connection",
                format!(
                    "must be at most {MAX_GOAL_CONNECTION} steps (got {})",
                    self.goal_connection
                ),
            ));
        }
        if self.heuristic != RankingHeuristic::None {
            if self.algorithm != PlannerAlgorithm::AoRrt {
                return Err(invalid(
                    "heuristic",
                    format!("applies to ao-rrt, not {}", self.algorithm.name()),
                ));
            }
            if self.fixed_horizon.is_some() {
                return Err(invalid(
                    "heuristic",
                    "applies to a free horizon (a fixed one ranks by its own bound)".into(),
                ));
            }
        }
        self.schedule.validate()?;
        if self.max_iter == 0 {
            return Err(PlanError::InvalidConfig {
                field: "max_iter",
                reason: "must be at least 1".into(),
            });
        }
        if self.max_nodes == Some(0) {
            return Err(PlanError::InvalidConfig {
                field: "max_nodes",
                reason: "must be at least 1".into(),
            });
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
                    "must be a whole number of steps of dt = {dt} (got {t} s = {n} steps)"
                ),
            });
        }
        Ok(Some(r as u32))
    }

    /// Nodes to reserve up front: the most the tree can hold (root + one per iteration),
    /// capped at [`RESERVE_LIMIT`] so a huge `max_iter` does not reserve gigabytes.
    pub fn node_capacity(&self) -> usize {
        let bound = self.max_iter.saturating_add(1);
        let bound = self.max_nodes.map_or(bound, |m| bound.min(m));
        bound.min(RESERVE_LIMIT)
    }
}

/// Most nodes reserved up front (beyond it the tree grows by amortised doubling).
pub const RESERVE_LIMIT: usize = 1 << 21;

#[cfg(test)]
mod tests {
    use super::*;
    use ocp::spec::ScheduleSpec;

    fn spec() -> PlannerSpec {
        PlannerSpec {
            algorithm: PlannerAlgorithm::Paper,
            prob_contr: 0.3,
            schedule: None,
            nearest: NearestKind::Linear,
            stop_at_first: true,
            max_iter: None,
            polish: false,
            goal_bias: 0.0,
            controls_per_extension: 1,
            fixed_horizon: None,
            time_weight: None,
            goal_connection: None,
            heuristic: RankingHeuristic::None,
            ao_rrt: None,
            sst: None,
        }
    }

    #[test]
    fn from_spec_defaults_to_the_problems_budget() {
        let c = PlannerConfig::from_spec(&spec(), 1000);
        assert_eq!(c.max_iter, 1000);
        assert_eq!(c.schedule, ProbSchedule::Constant(0.3));
        assert_eq!(c.nearest, NearestKind::Linear);
        assert!(c.stop_at_first);
        let c = PlannerConfig::from_spec(
            &PlannerSpec {
                max_iter: Some(50),
                ..spec()
            },
            1000,
        );
        assert_eq!(c.max_iter, 50);
    }

    #[test]
    fn schedule_ramp_defaults_to_max_iter() {
        let s = PlannerSpec {
            schedule: Some(ScheduleSpec {
                p_start: 0.1,
                p_end: 0.9,
                ramp_nodes: None,
            }),
            max_iter: Some(400),
            ..spec()
        };
        let c = PlannerConfig::from_spec(&s, 1000);
        assert_eq!(
            c.schedule,
            ProbSchedule::Linear {
                p_start: 0.1,
                p_end: 0.9,
                ramp_nodes: 400
            }
        );
    }

    #[test]
    fn from_spec_maps_the_new_keys() {
        let c = PlannerConfig::from_spec(&spec(), 1000);
        assert_eq!(c.goal_bias, 0.0);
        assert_eq!(c.controls_per_extension, 1);
        assert_eq!(c.fixed_horizon, None);
        assert_eq!(c.time_weight, DEFAULT_TIME_WEIGHT);
        assert_eq!(c.ao_rrt, AoRrtParams::default());
        assert_eq!(c.sst, SstParams::default());
        let mut s = PlannerSpec {
            algorithm: PlannerAlgorithm::Sst,
            goal_bias: 0.1,
            controls_per_extension: 3,
            fixed_horizon: Some(1.8),
            time_weight: Some(2.5),
            sst: Some(PlannerSpec::default_sst()),
            ..spec()
        };
        if let Some(t) = s.sst.as_mut() {
            t.selection_radius = 0.7;
            t.pruning_radius = 0.03;
            t.max_steps = 4;
            t.cost_weight = Some(0.25);
        }
        let c = PlannerConfig::from_spec(&s, 1000);
        assert_eq!(c.algorithm, PlannerAlgorithm::Sst);
        assert_eq!((c.goal_bias, c.controls_per_extension), (0.1, 3));
        assert_eq!((c.fixed_horizon, c.time_weight), (Some(1.8), 2.5));
        assert_eq!(
            c.sst,
            SstParams {
                selection_radius: 0.7,
                pruning_radius: 0.03,
                max_steps: 4,
                cost_weight: Some(0.25)
            }
        );
        let mut s = PlannerSpec {
            algorithm: PlannerAlgorithm::AoRrt,
            ao_rrt: Some(PlannerSpec::default_ao_rrt()),
            ..spec()
        };
        if let Some(a) = s.ao_rrt.as_mut() {
            a.cost_weight = 3.0;
            a.c_max = Some(4.0);
        }
        let c = PlannerConfig::from_spec(&s, 1000);
        assert_eq!(
            c.ao_rrt,
            AoRrtParams {
                cost_weight: 3.0,
                c_max: Some(4.0)
            }
        );
    }

    #[test]
    fn new_fields_are_validated() {
        let ok = PlannerConfig::sst(100);
        assert!(ok.validate().is_ok());
        let field = |c: PlannerConfig| match c.validate() {
            Err(PlanError::InvalidConfig { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            field(PlannerConfig {
                goal_bias: -0.1,
                ..ok
            }),
            "goal_bias"
        );
        assert_eq!(
            field(PlannerConfig {
                controls_per_extension: 0,
                ..ok
            }),
            "controls_per_extension"
        );
        assert_eq!(
            field(PlannerConfig {
                fixed_horizon: Some(0.0),
                ..ok
            }),
            "fixed_horizon"
        );
        assert_eq!(
            field(PlannerConfig {
                time_weight: f64::NAN,
                ..ok
            }),
            "time_weight"
        );
        let mut c = ok;
        c.sst.pruning_radius = -1.0;
        assert_eq!(field(c), "sst.pruning_radius");
        let mut c = ok;
        c.sst.max_steps = 0;
        assert_eq!(field(c), "sst.max_steps");
        let mut c = ok;
        c.ao_rrt.c_max = Some(0.0);
        assert_eq!(field(c), "ao_rrt.c_max");
        let fixed = |t| PlannerConfig {
            fixed_horizon: Some(t),
            ..ok
        };
        assert_eq!(fixed(1.8).horizon_steps(0.1), Ok(Some(18)));
        assert_eq!(ok.horizon_steps(0.1), Ok(None));
        assert!(fixed(1.85).horizon_steps(0.1).is_err());
        assert!(fixed(0.01).horizon_steps(0.1).is_err());
    }

    #[test]
    fn validation_and_capacity() {
        let mut c = PlannerConfig::paper(1000);
        assert!(c.validate().is_ok());
        assert_eq!(c.node_capacity(), 1001);
        c.max_nodes = Some(10);
        assert_eq!(c.node_capacity(), 10);
        c.max_iter = 0;
        assert!(c.validate().is_err());
        c.max_iter = usize::MAX;
        c.max_nodes = None;
        assert_eq!(c.node_capacity(), RESERVE_LIMIT);
    }
}
