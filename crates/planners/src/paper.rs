//! Algorithm 1 of the paper: a tree grown by random controls from the nearest node.
//!
//! Each iteration: x_rand uniform in the state box; the tree node nearest to x_rand
//! (Euclidean on x only); a control u from the mixed sampler; one step of the augmented ODE
//! from that node with u held over dt; the child is discarded if the step fails, x leaves
//! the state box or a checked state of the step collides with an obstacle (the
//! [`Stepper`](crate::Stepper)), else added; if it lies in the goal ball and is cheaper than the best so
//! far, its path becomes the best. The root itself is never tested against the goal, as in
//! the pseudocode.
//!
//! Random numbers per iteration, in order: NX for x_rand, then the control's (see
//! [`MixedControlSampler`](crate::MixedControlSampler)), from the executor's `ChaCha8Rng`
//! seeded with the run's seed. The stream does not depend on the nearest index, the
//! integrator or whether the step succeeds.
//!
//! With any of the options the paper does not have (`goal_bias`, more than one control per
//! extension, a fixed horizon, a goal connection) the step is the shared search's of
//! `search.rs` without pruning by cost: the nearest node on (x, t).

use std::marker::PhantomData;

use nalgebra::SVector;
use ocp::{Problem, System};
use rand_chacha::ChaCha8Rng;

use crate::error::PlanError;
use crate::executor::{Executor, Iteration, Termination};
use crate::nearest::{KdTreeIndex, LinearScan, NearestIndex};
use crate::observer::{Observer, PlannerEvent};
use crate::planner::{Counters, Outcome, Planner, Step};
use crate::result::{PlanResult, Solution};
use crate::sampler::ProbSchedule;
use crate::search::{Core, SearchState, dispatch_dim};
use crate::settings::{NearestKind, PlannerAlgorithm, PlannerSettings};
use crate::tree::Tree;

/// The paper's planner for one problem and settings, validated up front; plan as many
/// seeds and starts with it as needed.
#[derive(Debug, Clone)]
pub struct PaperPlanner<const NX: usize, const NU: usize, S: System<NX, NU>> {
    core: Core<NX, NU, S>,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> PaperPlanner<NX, NU, S> {
    /// Validate `settings` against `problem`; build the propagator and collision checker.
    pub fn new(
        problem: &Problem<NX, NU, S>,
        settings: &PlannerSettings,
    ) -> Result<Self, PlanError> {
        let core = Core::new(problem, settings, PlannerAlgorithm::Paper)?;
        let planner = Self { core };
        if planner.uses_search() {
            planner.core.check_dim()?;
        }
        Ok(planner)
    }

    crate::search::planner_accessors!();

    /// Whether an option beyond the paper is set, so the shared search runs.
    fn uses_search(&self) -> bool {
        let s = &self.core.settings;
        s.goal_bias > 0.0
            || s.controls_per_extension != 1
            || self.core.horizon.is_some()
            || s.goal_connection.is_some()
    }

    /// Plan from another start.
    pub fn plan_from<O: Observer<NX, NU> + ?Sized>(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        termination: &Termination,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        if self.uses_search() {
            let exec = Executor::new(*termination);
            return dispatch_dim!(NX, self.core.dim(), D => exec.run(
                &PaperOptions::<NX, NU, S, D> { core: &self.core },
                x0,
                seed,
                observer
            ));
        }
        match self.core.settings.nearest {
            NearestKind::Linear => {
                self.plan_with::<LinearScan<NX>, O>(x0, seed, termination, observer)
            }
            NearestKind::KdTree => {
                self.plan_with::<KdTreeIndex<NX>, O>(x0, seed, termination, observer)
            }
        }
    }

    /// Plan with a nearest-neighbour index of the caller's choice (ignoring
    /// `settings.nearest`), e.g. a k-d tree with another bucket size. The loop is
    /// monomorphised per index type. Only Algorithm 1 at its defaults uses `I` (the options
    /// run the shared search, see [`PaperPlanner::plan_from`]).
    pub fn plan_with<I: NearestIndex<NX>, O: Observer<NX, NU> + ?Sized>(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        termination: &Termination,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        if self.uses_search() {
            return self.plan_from(x0, seed, termination, observer);
        }
        let algorithm = Algorithm1::<NX, NU, S, I> {
            core: &self.core,
            index: PhantomData,
        };
        Executor::new(*termination).run(&algorithm, x0, seed, observer)
    }
}

/// Algorithm 1 at its defaults, with nearest-neighbour index `I`.
struct Algorithm1<'a, const NX: usize, const NU: usize, S: System<NX, NU>, I> {
    core: &'a Core<NX, NU, S>,
    index: PhantomData<fn() -> I>,
}

/// One run of Algorithm 1.
struct Algorithm1Search<const NX: usize, const NU: usize, I> {
    tree: Tree<NX, NU>,
    index: I,
    schedule: ProbSchedule,
    counters: Counters,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>, I: NearestIndex<NX>> Planner<NX, NU>
    for Algorithm1<'_, NX, NU, S, I>
{
    type Search = Algorithm1Search<NX, NU, I>;

    fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Self::Search {
        let capacity = termination.node_capacity();
        let mut index = I::with_capacity(capacity);
        index.insert(0, x0);
        Algorithm1Search {
            tree: Tree::with_root(*x0, capacity),
            index,
            schedule: self.core.settings.schedule(termination.max_iter),
            counters: Counters::default(),
        }
    }

    fn tree(search: &Self::Search) -> &Tree<NX, NU> {
        &search.tree
    }

    #[inline]
    fn step<O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut Self::Search,
        rng: &mut ChaCha8Rng,
        it: Iteration,
        observer: &mut O,
    ) -> Step {
        let core = self.core;
        let problem = &core.problem;
        let x_rand = problem.state_box.sample(rng);
        let near = search.index.nearest(&x_rand);
        let (u, _) = core
            .sampler
            .sample(search.schedule.p(search.tree.len()), rng);
        let z_near = search.tree.node(near);
        let (x_new, s_new) = match core.stepper.step(&z_near.x, z_near.cost, &u) {
            Ok(z) => z,
            Err(why) => {
                search.counters.reject(why);
                return Step::Continue;
            }
        };
        let new = search.tree.add_child(near, x_new, s_new, u);
        search.index.insert(new, &x_new);
        observer.observe(&PlannerEvent::NodeAdded {
            iteration: it.index,
            index: new,
            node: search.tree.node(new),
            parent: search.tree.node(near),
        });
        if problem.goal_reached(&x_new) && s_new < it.best_cost {
            return Step::Improved {
                node: new,
                connected_steps: 0,
            };
        }
        Step::Continue
    }

    fn finish(&self, search: Self::Search, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
        Outcome {
            tree: search.tree,
            best,
            counters: search.counters,
        }
    }
}

/// The paper's planner with options, in a metric space of dimension `D`.
struct PaperOptions<'a, const NX: usize, const NU: usize, S: System<NX, NU>, const D: usize> {
    core: &'a Core<NX, NU, S>,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>, const D: usize> Planner<NX, NU>
    for PaperOptions<'_, NX, NU, S, D>
{
    type Search = SearchState<NX, NU, D>;

    fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Self::Search {
        let root = self.core.point(x0, 0.0, 0.0, true);
        self.core.start_search(x0, termination, &root, false)
    }

    fn tree(search: &Self::Search) -> &Tree<NX, NU> {
        &search.tree
    }

    #[inline]
    fn step<O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut Self::Search,
        rng: &mut ChaCha8Rng,
        it: Iteration,
        observer: &mut O,
    ) -> Step {
        let core = self.core;
        let (x_s, t_s) = core.sample_state(rng);
        let q = core.point(&x_s, t_s, 0.0, true);
        let Some((near, _)) = search.index.nearest(&q) else {
            return Step::Exhausted;
        };
        let near = near as usize;
        let place = |x: &SVector<f64, NX>, depth: f64, cost: f64| core.point(x, depth, cost, true);
        let Some(u) = core.extend(search, near, &q, it.best_cost, rng, place) else {
            return Step::Continue;
        };
        let parent_depth = search.tree.node(near).depth;
        let Some(child) = core.admit(search, parent_depth, it.best_cost, false, place) else {
            return Step::Continue;
        };
        let new = core.add(search, near, it.index, u, &child, observer);
        // 6. Goal connection, and the outcome.
        core.conclude(search, new, &child, it, observer)
    }

    fn finish(&self, search: Self::Search, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
        search.into_outcome(best)
    }
}
