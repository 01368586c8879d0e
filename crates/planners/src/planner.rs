//! The [`Planner`] trait: one algorithm's iteration (sample, select, extend, admit), which
//! the [`crate::Executor`] runs in its loop; and [`DynPlanner`], any planner behind a
//! pointer, as the comparison runs them.
//!
//! A planner written outside this crate implements [`Planner`] for its own type and gets
//! [`DynPlanner`] for free; see `examples/custom_planner.rs` of the workspace root. Its
//! steps go through a [`Stepper`] (integrate, state box, obstacles: the one validity rule of
//! the shipped planners), whose [`Rejection`]s [`Counters::reject`] counts.

use nalgebra::SVector;
use ocp::{BoxBounds, CollisionChecker, Problem, Propagator, System};
use rand_chacha::ChaCha8Rng;

use crate::executor::{Executor, Iteration, Termination};
use crate::observer::Observer;
use crate::result::{PlanResult, Solution};
use crate::tree::Tree;

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Nothing the executor has to act on (a node added or a sample rejected).
    Continue,
    /// Tree node `node` ends a path into the goal ball cheaper than the best so far; its
    /// last `connected_steps` steps are a steering function's, not random controls.
    Improved {
        /// The path's last node.
        node: usize,
        /// Steps driven by a goal connection (0 for random controls only).
        connected_steps: usize,
    },
    /// Nothing is left to extend: the run ends.
    Exhausted,
}

/// Counts a planner keeps of what it threw away.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Children discarded because x left the state box.
    pub rejected_out_of_bounds: usize,
    /// Children discarded because the integration failed.
    pub rejected_integration: usize,
    /// Children discarded because a checked state of a step collides with an obstacle (0
    /// without obstacles): every colliding candidate of a best-of-k extension and every
    /// colliding goal connection counts (the two counters above count extensions all of
    /// whose candidates failed, by the last failure that was not a collision).
    pub rejected_collision: usize,
    /// Children discarded and nodes taken out of the search because they cannot lead to a
    /// better path.
    pub pruned: usize,
}

impl Counters {
    /// Count a child discarded for `why`.
    #[inline]
    pub fn reject(&mut self, why: Rejection) {
        match why {
            Rejection::Integration => self.rejected_integration += 1,
            Rejection::OutOfBounds => self.rejected_out_of_bounds += 1,
            Rejection::Collision => self.rejected_collision += 1,
        }
    }
}

/// Why [`Stepper::step`] discarded a child.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// The integration failed.
    Integration,
    /// x left the state box.
    OutOfBounds,
    /// A checked state of the step collides with an obstacle.
    Collision,
}

/// One step of a tree edge under the problem's validity rule, as every shipped planner takes
/// it: integrate (x, s) over dt under a constant u, then the state box at the knot, then the
/// obstacles at the problem's checked instants ([`CollisionChecker::step_collides`], only
/// when the problem has obstacles, so an obstacle-free step costs what it did before).
///
/// Build it once per planner ([`Stepper::new`], e.g. in [`crate::PlannerPlugin::build`]),
/// never per iteration: the collision checker precomputes its matrices. No step allocates.
#[derive(Debug, Clone)]
pub struct Stepper<const NX: usize, const NU: usize, S: System<NX, NU>> {
    propagator: Propagator<NX, NU, S>,
    state_box: BoxBounds<NX>,
    checker: CollisionChecker<NX, NU, S>,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Stepper<NX, NU, S> {
    /// The stepper of `problem`: its propagator, state box and obstacles.
    pub fn new(problem: &Problem<NX, NU, S>) -> Result<Self, crate::PlanError> {
        Ok(Self::with_propagator(problem, problem.propagator()?))
    }

    /// The stepper of `problem` with a propagator of the caller's.
    pub fn with_propagator(
        problem: &Problem<NX, NU, S>,
        propagator: Propagator<NX, NU, S>,
    ) -> Self {
        let checker = problem.collision_checker(&propagator);
        Self {
            propagator,
            state_box: problem.state_box,
            checker,
        }
    }

    /// The propagator.
    pub fn propagator(&self) -> &Propagator<NX, NU, S> {
        &self.propagator
    }

    /// The collision checker (empty without obstacles).
    pub fn checker(&self) -> &CollisionChecker<NX, NU, S> {
        &self.checker
    }

    /// Whether the problem has obstacles.
    #[inline]
    pub fn has_obstacles(&self) -> bool {
        !self.checker.is_empty()
    }

    /// (x, s) after one step from (x, s) under `u`, or why the child is discarded.
    #[inline]
    pub fn step(
        &self,
        x: &SVector<f64, NX>,
        s: f64,
        u: &SVector<f64, NU>,
    ) -> Result<(SVector<f64, NX>, f64), Rejection> {
        let Ok((x_new, s_new)) = self.propagator.step(x, s, u) else {
            return Err(Rejection::Integration);
        };
        if !self.state_box.contains(&x_new) {
            return Err(Rejection::OutOfBounds);
        }
        if !self.checker.is_empty() && self.checker.step_collides(x, u, &x_new) {
            return Err(Rejection::Collision);
        }
        Ok((x_new, s_new))
    }
}

/// What a finished search hands back: the tree (a planner that removed nodes renumbers it),
/// the best path in that numbering, and the counters.
#[derive(Debug, Clone)]
pub struct Outcome<const NX: usize, const NU: usize> {
    /// The tree.
    pub tree: Tree<NX, NU>,
    /// The best path, its node index in `tree`.
    pub best: Option<Solution<NX, NU>>,
    /// What was discarded.
    pub counters: Counters,
}

/// One sampling-based planning algorithm, as the [`Executor`] drives it.
///
/// The executor calls [`Planner::start`] once per run, then [`Planner::step`] once per
/// iteration with the run's random stream; when a step reports [`Step::Improved`] it records
/// the path and calls [`Planner::improved`] (unless the run stops at its first solution);
/// at the end [`Planner::finish`] hands back the tree. A planner keeps everything about one
/// run in its `Search` value, so one planner value serves many runs (and threads).
pub trait Planner<const NX: usize, const NU: usize> {
    /// Everything one run keeps: the tree, indices, scratch buffers, counters.
    type Search;

    /// A new search from `x0`: the tree holds the root only (reserve for
    /// [`Termination::node_capacity`] nodes).
    fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Self::Search;

    /// The search's tree (as it is during the run).
    fn tree(search: &Self::Search) -> &Tree<NX, NU>;

    /// One iteration, drawing its random numbers from `rng` only (so a seed fixes the run).
    /// Report every node added as [`crate::PlannerEvent::NodeAdded`] (recorders draw the
    /// tree from these); return [`Step::Improved`] only for a path into the goal ball
    /// cheaper than `iteration.best_cost`. Called once per iteration: it must not allocate
    /// (reserve in [`Planner::start`]; only a tree beyond [`Termination::node_capacity`]
    /// grows, by amortised doubling).
    fn step<O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut Self::Search,
        rng: &mut ChaCha8Rng,
        iteration: Iteration,
        observer: &mut O,
    ) -> Step;

    /// The path to `node` became the best, at `best_cost` (prune, re-rank). Default: nothing.
    fn improved(&self, search: &mut Self::Search, node: usize, best_cost: f64) {
        let _ = (search, node, best_cost);
    }

    /// The run is over: the tree, the best path (renumbered if nodes were removed) and the
    /// counters.
    fn finish(&self, search: Self::Search, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU>;

    /// N of a fixed horizon: every path has exactly N steps (the comparison then also shows
    /// the references at that N). Default: a free horizon.
    fn horizon_steps(&self) -> Option<u32> {
        None
    }
}

/// Any planner behind a pointer: what the comparison registers and runs.
pub trait DynPlanner<const NX: usize, const NU: usize>: Send + Sync {
    /// Plan from `x0` until `termination`, seeded with `seed`.
    fn plan_dyn(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        termination: &Termination,
        observer: &mut dyn Observer<NX, NU>,
    ) -> PlanResult<NX, NU>;

    /// N of a fixed horizon (`None`: free horizon).
    fn horizon_steps(&self) -> Option<u32>;
}

impl<const NX: usize, const NU: usize, P> DynPlanner<NX, NU> for P
where
    P: Planner<NX, NU> + Send + Sync,
{
    fn plan_dyn(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        termination: &Termination,
        observer: &mut dyn Observer<NX, NU>,
    ) -> PlanResult<NX, NU> {
        Executor::new(*termination).run(self, x0, seed, observer)
    }

    fn horizon_steps(&self) -> Option<u32> {
        Planner::horizon_steps(self)
    }
}
