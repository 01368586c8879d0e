//! Algorithm 1 of the paper: a tree grown by random controls from the nearest node.
//!
//! Each iteration: x_rand uniform in the state box; the tree node nearest to x_rand
//! (Euclidean on x only); a control u from the mixed sampler; one step of the augmented ODE
//! from that node with u held over dt; the child is discarded if the step fails or x leaves
//! the state box, else added; if it lies in the goal ball and is cheaper than the best so
//! far, its path becomes the best. The root itself is never tested against the goal, as in
//! the pseudocode.
//!
//! Random numbers per iteration, in order: NX for x_rand, then the control's (see
//! [`MixedControlSampler`]), from a `ChaCha8Rng` seeded with the run's seed. The stream does not depend on the nearest
//! index, the integrator or whether the step succeeds.

use nalgebra::SVector;
use ocp::spec::{NearestKind, PlannerAlgorithm};
use ocp::{Problem, Propagator, System};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::config::PlannerConfig;
use crate::error::PlanError;
use crate::nearest::{KdTreeIndex, LinearScan, NearestIndex};
use crate::observer::{Observer, PlannerEvent};
use crate::result::{Incumbent, PlanResult, StopReason};
use crate::search::Core;
use crate::tree::Tree;

/// The paper's planner for one problem and configuration, validated up front; plan as many
/// seeds and starts with it as needed.
///
/// At the defaults of the options the paper does not have (`goal_bias` 0, one control per
/// extension, free horizon) this is Algorithm 1 exactly; with any of them it runs the shared
/// search loop of [`crate::search`] without pruning (the nearest node on (x, t)).
#[derive(Debug, Clone)]
pub struct PaperPlanner<const NX: usize, const NU: usize, S: System<NX, NU>> {
    core: Core<NX, NU, S>,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> PaperPlanner<NX, NU, S> {
    /// Validate `config` against `problem` and build the propagator.
    pub fn new(problem: &Problem<NX, NU, S>, config: &PlannerConfig) -> Result<Self, PlanError> {
        let config = PlannerConfig {
            algorithm: PlannerAlgorithm::Paper,
            ..*config
        };
        Ok(Self {
            core: Core::new(problem, &config)?,
        })
    }

    /// The problem being solved.
    pub fn problem(&self) -> &Problem<NX, NU, S> {
        &self.core.problem
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.core.config
    }

    /// The propagator the tree is grown with.
    pub fn propagator(&self) -> &Propagator<NX, NU, S> {
        &self.core.propagator
    }

    /// N = T / dt of a fixed horizon.
    pub fn horizon_steps(&self) -> Option<u32> {
        self.core.horizon
    }

    /// Plan from the problem's start `x0`.
    pub fn plan<O: Observer<NX, NU>>(&self, seed: u64, observer: &mut O) -> PlanResult<NX, NU> {
        self.plan_from(&self.core.problem.x0, seed, observer)
    }

    /// Plan from another start.
    pub fn plan_from<O: Observer<NX, NU>>(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        if self.core.uses_search() {
            return self.core.run(x0, seed, observer);
        }
        match self.core.config.nearest {
            NearestKind::Linear => self.plan_with::<LinearScan<NX>, O>(x0, seed, observer),
            NearestKind::KdTree => self.plan_with::<KdTreeIndex<NX>, O>(x0, seed, observer),
        }
    }

    /// Plan with a nearest-neighbour index of the caller's choice (ignoring `config.nearest`),
    /// e.g. a k-d tree with another bucket size. The loop is monomorphised per index type.
    /// Only the paper's loop at its defaults uses `I` (the options run the shared search loop,
    /// see [`PaperPlanner::plan_from`]).
    pub fn plan_with<I: NearestIndex<NX>, O: Observer<NX, NU>>(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        if self.core.uses_search() {
            return self.core.run(x0, seed, observer);
        }
        let cfg = &self.core.config;
        let problem = &self.core.problem;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let capacity = cfg.node_capacity();
        let mut tree = Tree::with_root(*x0, capacity);
        let mut index = I::with_capacity(capacity);
        index.insert(0, x0);

        let mut best_cost = f64::INFINITY;
        let mut incumbent = Incumbent::new();
        let mut rejected_out_of_bounds = 0;
        let mut rejected_integration = 0;
        let mut iterations = 0;
        let mut stop_reason = StopReason::MaxIterations;

        if cfg.max_nodes.is_some_and(|m| tree.len() >= m) {
            stop_reason = StopReason::MaxNodes;
        } else {
            for iteration in 1..=cfg.max_iter {
                iterations = iteration;
                let x_rand = problem.state_box.sample(&mut rng);
                let near = index.nearest(&x_rand);
                let (u, _) = self
                    .core
                    .sampler
                    .sample(cfg.schedule.p(tree.len()), &mut rng);
                let z_near = tree.node(near);
                let Ok((x_new, s_new)) = self.core.propagator.step(&z_near.x, z_near.cost, &u)
                else {
                    rejected_integration += 1;
                    continue;
                };
                if !problem.state_box.contains(&x_new) {
                    rejected_out_of_bounds += 1;
                    continue;
                }
                let new = tree.add_child(near, x_new, s_new, u);
                index.insert(new, &x_new);
                observer.observe(&PlannerEvent::NodeAdded {
                    iteration,
                    index: new,
                    node: tree.node(new),
                    parent: tree.node(near),
                });
                if problem.goal_reached(&x_new) && s_new < best_cost {
                    best_cost = s_new;
                    incumbent.improve(&tree, new, 0, iteration, observer);
                    if cfg.stop_at_first {
                        stop_reason = StopReason::FirstSolution;
                        break;
                    }
                }
                if cfg.max_nodes.is_some_and(|m| tree.len() >= m) {
                    stop_reason = StopReason::MaxNodes;
                    break;
                }
            }
        }
        observer.observe(&PlannerEvent::Finished {
            iterations,
            reason: stop_reason,
        });
        PlanResult {
            tree,
            best: incumbent.best,
            first: incumbent.first,
            history: incumbent.history,
            iterations,
            rejected_out_of_bounds,
            rejected_integration,
            pruned: 0,
            stop_reason,
        }
    }
}
