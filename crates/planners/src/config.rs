//! Planner settings, built from a problem file's `[planners.NAME]` table or in code, and
//! validated before planning starts.

use ocp::spec::{NearestKind, PlannerAlgorithm, PlannerSpec};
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
}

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
        }
    }

    /// The same config with another nearest-neighbour index.
    pub fn with_nearest(self, nearest: NearestKind) -> Self {
        Self { nearest, ..self }
    }

    /// Check ranges: probabilities in [0, 1], at least one iteration, `max_nodes` >= 1.
    pub fn validate(&self) -> Result<(), PlanError> {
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
