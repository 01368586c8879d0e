//! The one planning loop: the [`Executor`] runs a [`Planner`] step by step, owns the
//! termination ([`Termination`]), the random stream, the incumbent (first and best path,
//! every improvement) and the observer, and records why it stopped (argmin's `Executor`,
//! OMPL's `PlannerTerminationCondition`).

use std::time::{Duration, Instant};

use nalgebra::SVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::observer::{Observer, PlannerEvent};
use crate::planner::{Planner, Step};
use crate::result::{Incumbent, PlanResult, StopReason};

/// Most iterations a run may be given.
pub const MAX_ITERATIONS: usize = 1 << 32;

/// Most nodes reserved up front (beyond it the tree grows by amortised doubling).
pub const RESERVE_LIMIT: usize = 1 << 21;

/// The wall clock is read every this many iterations when a time limit is set.
const CLOCK_EVERY: usize = 64;

/// When a run stops: whichever comes first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Termination {
    /// Iteration budget (the paper: floor(t_max / dt)).
    pub max_iter: usize,
    /// Stop once the tree has this many nodes.
    pub max_nodes: Option<usize>,
    /// Stop at the first path into the goal ball.
    pub stop_at_first: bool,
    /// Stop after this much wall time (checked every 64 iterations).
    pub time_limit: Option<Duration>,
    /// Stop at this instant, a deadline set from outside the run (a command's
    /// `--time-limit`); a run stopped by it, or not started because it had passed, ends
    /// with [`StopReason::Deadline`]: unfinished, not a result of its own budget.
    pub deadline: Option<Instant>,
}

impl Termination {
    /// `max_iter` iterations, nothing else.
    pub fn iterations(max_iter: usize) -> Self {
        Self {
            max_iter,
            max_nodes: None,
            stop_at_first: false,
            time_limit: None,
            deadline: None,
        }
    }

    /// The same, stopping at the first solution.
    pub fn stop_at_first(self) -> Self {
        Self {
            stop_at_first: true,
            ..self
        }
    }

    /// The same, stopping at `nodes` tree nodes.
    pub fn with_max_nodes(self, nodes: usize) -> Self {
        Self {
            max_nodes: Some(nodes),
            ..self
        }
    }

    /// The same, stopping after `limit` of wall time.
    pub fn with_time_limit(self, limit: Duration) -> Self {
        Self {
            time_limit: Some(limit),
            ..self
        }
    }

    /// The same, stopping at `deadline` (see [`Termination::deadline`]).
    pub fn with_deadline(self, deadline: Instant) -> Self {
        Self {
            deadline: Some(deadline),
            ..self
        }
    }

    /// Whether the deadline has passed.
    fn past_deadline(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Check the ranges: 1..=[`MAX_ITERATIONS`] iterations, at least one node, a time limit
    /// above zero.
    pub fn validate(&self) -> Result<(), crate::PlanError> {
        let invalid = |field: &'static str, reason: String| {
            Err(crate::PlanError::InvalidConfig { field, reason })
        };
        if !(1..=MAX_ITERATIONS).contains(&self.max_iter) {
            return invalid(
                "max_iter",
                format!("must be in 1..={MAX_ITERATIONS} (got {})", self.max_iter),
            );
        }
        if self.max_nodes == Some(0) {
            return invalid("max_nodes", "must be at least 1".into());
        }
        if self.time_limit == Some(Duration::ZERO) {
            return invalid("time_limit", "must be > 0 s".into());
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

/// What a step is told about the run.
#[derive(Debug, Clone, Copy)]
pub struct Iteration {
    /// 1-based iteration.
    pub index: usize,
    /// Cost of the best path so far (+inf before the first).
    pub best_cost: f64,
}

/// Runs planners under one termination condition.
#[derive(Debug, Clone, Copy)]
pub struct Executor {
    termination: Termination,
}

impl Executor {
    /// An executor that stops runs by `termination`.
    pub fn new(termination: Termination) -> Self {
        Self { termination }
    }

    /// The termination condition.
    pub fn termination(&self) -> &Termination {
        &self.termination
    }

    /// Plan from `x0` with `planner`, its random numbers from a `ChaCha8Rng` seeded with
    /// `seed`; every event goes to `observer`.
    pub fn run<const NX: usize, const NU: usize, P, O>(
        &self,
        planner: &P,
        x0: &SVector<f64, NX>,
        seed: u64,
        observer: &mut O,
    ) -> PlanResult<NX, NU>
    where
        P: Planner<NX, NU> + ?Sized,
        O: Observer<NX, NU> + ?Sized,
    {
        let t = &self.termination;
        if t.past_deadline() {
            return PlanResult::not_started(*x0, StopReason::Deadline);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut search = planner.start(x0, t);
        let mut incumbent = Incumbent::new();
        let mut iterations = 0;
        let mut stop_reason = StopReason::MaxIterations;
        let nodes_full =
            |search: &P::Search| t.max_nodes.is_some_and(|m| P::tree(search).len() >= m);
        if nodes_full(&search) {
            stop_reason = StopReason::MaxNodes;
        } else {
            for index in 1..=t.max_iter {
                if index % CLOCK_EVERY == 0 {
                    if t.time_limit
                        .is_some_and(|limit| incumbent.elapsed() >= limit)
                    {
                        stop_reason = StopReason::TimeLimit;
                        break;
                    }
                    if t.past_deadline() {
                        stop_reason = StopReason::Deadline;
                        break;
                    }
                }
                iterations = index;
                let it = Iteration {
                    index,
                    best_cost: incumbent.best_cost(),
                };
                match planner.step(&mut search, &mut rng, it, observer) {
                    Step::Continue => {}
                    Step::Exhausted => {
                        stop_reason = StopReason::Exhausted;
                        break;
                    }
                    Step::Improved {
                        node,
                        connected_steps,
                    } => {
                        incumbent.improve(P::tree(&search), node, connected_steps, index, observer);
                        if t.stop_at_first {
                            stop_reason = StopReason::FirstSolution;
                            break;
                        }
                        planner.improved(&mut search, node, incumbent.best_cost());
                    }
                }
                if nodes_full(&search) {
                    stop_reason = StopReason::MaxNodes;
                    break;
                }
            }
        }
        observer.observe(&PlannerEvent::Finished {
            iterations,
            reason: stop_reason,
        });
        let (best, first, history) = incumbent.into_parts();
        let outcome = planner.finish(search, best);
        PlanResult {
            tree: outcome.tree,
            best: outcome.best,
            first,
            history,
            iterations,
            rejected_out_of_bounds: outcome.counters.rejected_out_of_bounds,
            rejected_integration: outcome.counters.rejected_integration,
            rejected_collision: outcome.counters.rejected_collision,
            pruned: outcome.counters.pruned,
            stop_reason,
        }
    }
}
