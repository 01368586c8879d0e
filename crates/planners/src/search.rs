//! What `ao-rrt`, `sst` and the paper's planner with its options (goal bias, best of k
//! controls, fixed horizon, goal connection) share: the validated [`Core`] of a planner, the
//! metric space its nodes live in, and the [`SearchState`] of one run with the pieces of an
//! iteration as named methods (sample, extend, admit, add, connect, deactivate, remove dead
//! leaves). Each algorithm's file composes them into its step.
//!
//! Nodes are compared in a metric space of dimension D = NX + extra: the state x, then
//! w_t t (t = depth dt) with a fixed horizon, then w_c c (the accumulated cost) for `ao-rrt`
//! and for `sst` with a `cost_weight`. D is a const generic chosen at run time from NX and
//! the extra coordinates (D <= [`MAX_METRIC_DIM`], see [`dispatch_dim!`]), so points are fixed-size arrays
//! and the loop does not allocate (see [`crate::kd`]).
//!
//! The shared pieces of one iteration:
//! 1. sample ([`Core::sample_state`]): with probability `goal_bias` the goal (t = T with a
//!    fixed horizon), else x uniform in the state box (and t uniform in [0, T]);
//! 2. select: the algorithm's;
//! 3. extend ([`Core::extend`]): `controls_per_extension` random controls from the mixed
//!    sampler, each held for one step (`sst`: 1..=`max_steps` steps), from the selected
//!    node, each step through the [`Stepper`] (integrate, state box, obstacles at the checked
//!    instants); candidates of which a step fails to integrate, leaves the state box or
//!    collides are dropped, the one nearest to the sample is kept;
//! 4. admit ([`Core::admit`]): with a fixed horizon a child at depth N outside the goal ball
//!    is dropped, and so is one that cannot reach the goal ball in the steps left
//!    ([`Core::cost_to_go`] = +inf, linear systems); with branch and bound (`ao-rrt`, `sst`)
//!    a child whose cost plus that bound is at least the best path's cost; and an exact
//!    duplicate of an indexed point;
//! 5. add ([`Core::add`]) the child;
//! 6. goal connection ([`Core::connect`], `goal_connection = M`, linear systems): from a new
//!    node that is not a goal node, the exact least-energy control sequence into the goal
//!    ball over m steps (m in 1..=M; with a fixed horizon only m = the steps left, if at
//!    most M) is computed (see `steer.rs`); the cheapest that stays within the control
//!    bounds and beats the best path is re-simulated with the [`Stepper`], and if it stays
//!    in the state box, collides nowhere (else counted in `rejected_collision`) and ends in
//!    the ball its nodes join the tree (never extended) and it becomes the best. This is a steering function, not random controls:
//!    [`crate::Improvement`] records how many of the best path's last steps it drove.
//!
//! Random numbers per iteration, in order: the goal coin (only if `goal_bias` > 0), NX for x
//! (not for a goal sample), one for t (fixed horizon, not for a goal sample), one for c
//! (`ao-rrt` once costs are sampled), then per control the sampler's draws and (`sst` with
//! `max_steps` > 1) one for the number of steps. The goal connection draws none.

use nalgebra::SVector;
use ocp::{Problem, System};
use rand::Rng;

use crate::bounds::{ToGo, bound_in, to_go_table};
use crate::error::PlanError;
use crate::executor::Termination;
use crate::index::MetricIndex;
use crate::kd::dist2;
use crate::observer::{Observer, PlannerEvent};
use crate::planner::{Counters, Outcome, Rejection, Stepper};
use crate::result::Solution;
use crate::sampler::{MixedControlSampler, ProbSchedule};
use crate::settings::{PlannerAlgorithm, PlannerSettings, RankingHeuristic};
use crate::steer::{Connection, GoalSteer};
use crate::tree::Tree;

/// Largest dimension of the metric space (states plus time and cost coordinates) the search
/// planners are instantiated for.
pub const MAX_METRIC_DIM: usize = 8;

/// No node.
pub(crate) const NONE: u32 = u32::MAX;

/// Where a node stands in the search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum NodeStatus {
    /// In the nearest-neighbour index (extendable).
    Active,
    /// Out of the index (dominated, or cannot beat the best), still in the tree.
    Inactive,
    /// An intermediate node of a multi-step edge, or a node that is never extended.
    Internal,
    /// Removed (SST's dominated leaves); dropped from the returned tree.
    Dead,
}

/// Run `$body` with `const D` set to `$d` (1..=8): the metric-space dimension as a const
/// generic. `$nx` is the state dimension NX in scope: D is NX plus at most two extra
/// coordinates (time, cost), so only D in NX..=NX + 2 is instantiated; the other arms are
/// `if const { false }` blocks, which the compiler does not generate code for (this keeps
/// the build time of every system to 3 instantiations of each planner instead of 8).
macro_rules! dispatch_dim {
    ($nx:expr, $d:expr, $D:ident => $body:expr) => {
        match $d {
            1 => crate::search::dispatch_dim!(@arm $nx, 1, $D => $body),
            2 => crate::search::dispatch_dim!(@arm $nx, 2, $D => $body),
            3 => crate::search::dispatch_dim!(@arm $nx, 3, $D => $body),
            4 => crate::search::dispatch_dim!(@arm $nx, 4, $D => $body),
            5 => crate::search::dispatch_dim!(@arm $nx, 5, $D => $body),
            6 => crate::search::dispatch_dim!(@arm $nx, 6, $D => $body),
            7 => crate::search::dispatch_dim!(@arm $nx, 7, $D => $body),
            8 => crate::search::dispatch_dim!(@arm $nx, 8, $D => $body),
            _ => unreachable!("dimension checked by Core::check_dim"),
        }
    };
    (@arm $nx:expr, $k:literal, $D:ident => $body:expr) => {{
        const $D: usize = $k;
        if const { $nx <= $k && $k <= $nx + 2 } {
            $body
        } else {
            unreachable!("the metric dimension is NX plus at most 2")
        }
    }};
}
pub(crate) use dispatch_dim;

/// The accessors every shipped planner type has over its [`Core`] (`self.core`), and `plan`
/// from the problem's own start through its `plan_from`.
macro_rules! planner_accessors {
    () => {
        /// The problem being solved.
        pub fn problem(&self) -> &ocp::Problem<NX, NU, S> {
            &self.core.problem
        }

        /// The settings.
        pub fn settings(&self) -> &crate::settings::PlannerSettings {
            &self.core.settings
        }

        /// The propagator the tree is grown with.
        pub fn propagator(&self) -> &ocp::Propagator<NX, NU, S> {
            self.core.stepper.propagator()
        }

        /// The steps of the tree: propagator, state box and collision checker.
        pub fn stepper(&self) -> &crate::planner::Stepper<NX, NU, S> {
            &self.core.stepper
        }

        /// N = T / dt of a fixed horizon.
        pub fn horizon_steps(&self) -> Option<u32> {
            self.core.horizon
        }

        /// Plan from the problem's start `x0`.
        pub fn plan<O: crate::observer::Observer<NX, NU> + ?Sized>(
            &self,
            seed: u64,
            termination: &crate::executor::Termination,
            observer: &mut O,
        ) -> crate::result::PlanResult<NX, NU> {
            self.plan_from(&self.core.problem.x0, seed, termination, observer)
        }
    };
}
pub(crate) use planner_accessors;

/// A search planner's public type `$name` (its core, `new`, the accessors, `plan_from`
/// dispatching to `$inner`, the algorithm in a metric space of dimension D) and `$inner`
/// itself; the doc comment inside the call documents `$name`.
macro_rules! search_planner {
    ($(#[$doc:meta])* $name:ident, $inner:ident, $algorithm:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone)]
        pub struct $name<const NX: usize, const NU: usize, S: System<NX, NU>> {
            core: Core<NX, NU, S>,
        }

        impl<const NX: usize, const NU: usize, S: System<NX, NU>> $name<NX, NU, S> {
            /// Validate `settings` against `problem`; build the propagator and collision checker.
            pub fn new(
                problem: &Problem<NX, NU, S>,
                settings: &PlannerSettings,
            ) -> Result<Self, PlanError> {
                let core = Core::new(problem, settings, $algorithm)?;
                core.check_dim()?;
                Ok(Self { core })
            }

            crate::search::planner_accessors!();

            /// Plan from another start.
            pub fn plan_from<O: Observer<NX, NU> + ?Sized>(
                &self,
                x0: &SVector<f64, NX>,
                seed: u64,
                termination: &Termination,
                observer: &mut O,
            ) -> PlanResult<NX, NU> {
                let exec = Executor::new(*termination);
                crate::search::dispatch_dim!(NX, self.core.dim(), D => exec.run(
                    &$inner::<NX, NU, S, D> { core: &self.core },
                    x0,
                    seed,
                    observer
                ))
            }
        }

        /// The algorithm in a metric space of dimension `D`.
        struct $inner<'a, const NX: usize, const NU: usize, S: System<NX, NU>, const D: usize> {
            core: &'a Core<NX, NU, S>,
        }
    };
}
pub(crate) use search_planner;

/// What every search planner is built from: the problem, its stepper (propagator and
/// collision checker, built once) and sampler, the validated settings, the algorithm and the
/// fixed horizon in steps.
#[derive(Debug, Clone)]
pub(crate) struct Core<const NX: usize, const NU: usize, S: System<NX, NU>> {
    pub(crate) problem: Problem<NX, NU, S>,
    pub(crate) stepper: Stepper<NX, NU, S>,
    pub(crate) sampler: MixedControlSampler<NU>,
    pub(crate) settings: PlannerSettings,
    pub(crate) algorithm: PlannerAlgorithm,
    pub(crate) horizon: Option<u32>,
    /// With a fixed horizon and a linear system: per number of steps to go k = 0..=N, the
    /// data of [`Core::cost_to_go`].
    pub(crate) to_go: Vec<ToGo<NX>>,
    /// With `goal_connection`: the steering data (linear systems).
    steer: Option<GoalSteer<NX, NU>>,
}

/// A child that passed [`Core::admit`]: the end of the kept chain of steps.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Admitted<const NX: usize, const D: usize> {
    pub(crate) x: SVector<f64, NX>,
    pub(crate) cost: f64,
    pub(crate) depth: u32,
    /// At the fixed horizon's last step (never extended).
    pub(crate) at_end: bool,
    /// In the goal ball (at depth N with a fixed horizon).
    pub(crate) goal: bool,
    /// A goal node cheaper than the best path.
    pub(crate) improves: bool,
    /// Its point in the metric space.
    pub(crate) point: [f64; D],
}

/// The state of one search run: the tree, each node's status, the index of the active
/// nodes, the counters and the scratch buffers of an extension (reserved up front, so an
/// iteration allocates nothing).
#[derive(Debug)]
pub(crate) struct SearchState<const NX: usize, const NU: usize, const D: usize> {
    pub(crate) tree: Tree<NX, NU>,
    pub(crate) status: Vec<NodeStatus>,
    /// Children per node (kept only when leaves are removed, `sst`).
    children: Option<Vec<u32>>,
    pub(crate) index: MetricIndex<D>,
    pub(crate) counters: Counters,
    pub(crate) schedule: ProbSchedule,
    /// The steps of the candidate being integrated, and of the kept one.
    cand: Vec<(SVector<f64, NX>, f64)>,
    pub(crate) chain: Vec<(SVector<f64, NX>, f64)>,
    /// The steps of a goal connection.
    link: Vec<(SVector<f64, NX>, f64, SVector<f64, NU>)>,
}

impl<const NX: usize, const NU: usize, const D: usize> SearchState<NX, NU, D> {
    /// Take node `i` out of the active set (if it is in it); `point` is where it is indexed.
    pub(crate) fn deactivate(&mut self, i: usize, point: &[f64; D]) {
        if self.status[i] == NodeStatus::Active {
            self.index.remove(i as u32, point);
            self.status[i] = NodeStatus::Inactive;
        }
    }

    /// Append the steps (x, s, u) below node `from` as internal nodes, telling the observer;
    /// the last node's index.
    pub(crate) fn add_chain<O: Observer<NX, NU> + ?Sized>(
        &mut self,
        from: usize,
        iteration: usize,
        steps: impl Iterator<Item = (SVector<f64, NX>, f64, SVector<f64, NU>)>,
        observer: &mut O,
    ) -> usize {
        let mut prev = from;
        for (x, s, u) in steps {
            let i = self.tree.add_child(prev, x, s, u);
            self.status.push(NodeStatus::Internal);
            if let Some(children) = &mut self.children {
                children.push(0);
                children[prev] += 1;
            }
            observer.observe(&PlannerEvent::NodeAdded {
                iteration,
                index: i,
                node: self.tree.node(i),
                parent: self.tree.node(prev),
            });
            prev = i;
        }
        prev
    }

    /// Remove `i` and its ancestors while they are inactive leaves, never the root nor
    /// `pinned` (the best path's end); needs the children counts (`sst`).
    pub(crate) fn remove_dead_leaves(&mut self, mut i: usize, pinned: u32) {
        let Some(children) = &mut self.children else {
            return;
        };
        while i != 0
            && i as u32 != pinned
            && matches!(self.status[i], NodeStatus::Inactive | NodeStatus::Internal)
            && children[i] == 0
        {
            self.status[i] = NodeStatus::Dead;
            self.counters.pruned += 1;
            let p = self.tree.node(i).parent().expect("not the root");
            children[p] -= 1;
            i = p;
        }
    }

    /// The tree without its dead nodes (their descendants are dead too), the best path's
    /// end renumbered, and the counters.
    pub(crate) fn into_outcome(self, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
        if !self.status.contains(&NodeStatus::Dead) {
            return Outcome {
                tree: self.tree,
                best,
                counters: self.counters,
            };
        }
        let live = self
            .status
            .iter()
            .filter(|&&s| s != NodeStatus::Dead)
            .count();
        let mut out = Tree::with_root(self.tree.root().x, live);
        let mut map = vec![NONE; self.tree.len()];
        map[0] = 0;
        for (i, n) in self.tree.nodes().iter().enumerate().skip(1) {
            if self.status[i] == NodeStatus::Dead {
                continue;
            }
            let p = map[n.parent().expect("not the root")];
            debug_assert_ne!(p, NONE, "a live node's parent is live");
            map[i] = out.add_child(p as usize, n.x, n.cost, n.control) as u32;
        }
        let best = best.map(|mut b| {
            b.node = map[b.node] as usize;
            b
        });
        Outcome {
            tree: out,
            best,
            counters: self.counters,
        }
    }
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Core<NX, NU, S> {
    /// Validate `settings` for `algorithm` against `problem`; build the stepper (propagator
    /// and collision checker), the sampler, the bound tables and the steering data.
    pub(crate) fn new(
        problem: &Problem<NX, NU, S>,
        settings: &PlannerSettings,
        algorithm: PlannerAlgorithm,
    ) -> Result<Self, PlanError> {
        settings.validate(algorithm)?;
        let horizon = settings.horizon_steps(problem.dt)?;
        let stepper = Stepper::new(problem)?;
        let sampler = if settings.min_p() < 1.0 {
            MixedControlSampler::new(problem.control_box).map_err(|e| {
                // Name the key that sets the smallest p.
                let field = match settings.schedule {
                    Some(s) if s.p_start <= s.p_end => "schedule.p_start",
                    Some(_) => "schedule.p_end",
                    None => "prob_contr",
                };
                // The sampler's own message starts "integer controls are drawn": say it once.
                let reason = match e {
                    PlanError::NoIntegerControl { dim, u_min, u_max } => format!(
                        "is below 1, so integer controls are drawn, but [u_min[{dim}], \
                         u_max[{dim}]] = [{u_min}, {u_max}] contains no integer"
                    ),
                    other => format!("is below 1, so integer controls are drawn, but {other}"),
                };
                PlanError::InvalidConfig { field, reason }
            })?
        } else {
            MixedControlSampler::new(problem.control_box)
                .unwrap_or_else(|_| MixedControlSampler::continuous_only(problem.control_box))
        };
        let to_go = horizon.map_or_else(Vec::new, |n| to_go_table(problem, n));
        let not_linear = |field: &'static str, what: &str| PlanError::InvalidConfig {
            field,
            reason: format!(
                "needs a linear system with a control-energy cost ({what} of linear dynamics); \
                 `{}` is not linear",
                problem.system.name()
            ),
        };
        let steer = match settings.goal_connection {
            None => None,
            Some(m) => Some(GoalSteer::new(problem, m).ok_or_else(|| {
                not_linear(
                    "goal_connection",
                    "the connection is the exact minimum-energy control",
                )
            })?),
        };
        if settings.heuristic == RankingHeuristic::IncumbentHorizon
            && to_go_table(problem, 1).is_empty()
        {
            return Err(not_linear(
                "heuristic",
                "the heuristic is the step Gramian's energy bound",
            ));
        }
        let core = Self {
            problem: problem.clone(),
            stepper,
            sampler,
            settings: *settings,
            algorithm,
            horizon,
            to_go,
            steer,
        };
        Ok(core)
    }

    /// An error unless the metric space has at most [`MAX_METRIC_DIM`] dimensions (what
    /// [`dispatch_dim!`] instantiates).
    pub(crate) fn check_dim(&self) -> Result<(), PlanError> {
        if self.dim() > MAX_METRIC_DIM {
            return Err(PlanError::UnsupportedDimension {
                algorithm: self.algorithm.name(),
                nx: NX,
                dims: self.dim(),
            });
        }
        Ok(())
    }

    /// N of a fixed horizon, `u32::MAX` for a free one.
    #[inline]
    pub(crate) fn n_fixed(&self) -> u32 {
        self.horizon.unwrap_or(u32::MAX)
    }

    /// An admissible lower bound on the cost from `x` to the goal ball in exactly `k` more
    /// steps (+inf if no admissible control reaches it), for a fixed horizon and a linear
    /// system: the unconstrained minimum energy to move A_d^k x into the ball is at least
    /// dt/2 d^2 / lambda (lambda an upper bound of the Gramian's largest eigenvalue), d the
    /// distance of A_d^k x to the ball; and k controls within the bounds move each state
    /// coordinate at most sum_j |A_d^j B_d| |u|_max, so a ball farther than goal_tol from
    /// that box of displacements is out of reach. With a time weight rho, the k steps' time
    /// cost rho k dt is added (paid by every path of exactly k more steps). 0 where no table
    /// applies. The bounds are shrunk by 1e-9 relative so integrator rounding never prunes a
    /// real path.
    #[inline]
    pub(crate) fn cost_to_go(&self, x: &SVector<f64, NX>, k: u32) -> f64 {
        bound_in(&self.to_go, &self.problem.goal, self.problem.goal_tol, x, k)
    }

    /// The fixed horizon's bound from a node at `depth` (0 for a free horizon).
    #[inline]
    pub(crate) fn bound_at(&self, x: &SVector<f64, NX>, depth: u32) -> f64 {
        self.cost_to_go(x, self.n_fixed().saturating_sub(depth))
    }

    /// Weight of the cost coordinate, if the metric has one.
    pub(crate) fn cost_weight(&self) -> Option<f64> {
        match self.algorithm {
            // The kinodynamic planners are not built on this core (kino.rs).
            PlannerAlgorithm::Paper | PlannerAlgorithm::KrrtStar | PlannerAlgorithm::KfmtStar => {
                None
            }
            PlannerAlgorithm::AoRrt => Some(self.settings.ao_rrt_params().cost_weight),
            PlannerAlgorithm::Sst => self.settings.sst_params().cost_weight,
        }
    }

    /// Dimension of the metric space: x, then time (fixed horizon), then cost.
    pub(crate) fn dim(&self) -> usize {
        NX + usize::from(self.horizon.is_some()) + usize::from(self.cost_weight().is_some())
    }

    /// (x, w_t t, w_c cost) with t = depth dt (`depth` in steps, possibly fractional for
    /// samples); `with_cost = false` zeroes the cost coordinate.
    #[inline]
    pub(crate) fn point<const D: usize>(
        &self,
        x: &SVector<f64, NX>,
        depth: f64,
        cost: f64,
        with_cost: bool,
    ) -> [f64; D] {
        let mut p = [0.0; D];
        for i in 0..NX {
            p[i] = x[i] + 0.0;
        }
        let mut k = NX;
        if self.horizon.is_some() {
            p[k] = self.settings.time_weight() * self.problem.dt * depth;
            k += 1;
        }
        if let Some(w) = self.cost_weight()
            && with_cost
        {
            p[k] = w * cost;
        }
        p
    }

    /// A search holding the root at `x0` (indexed at `root_point`); `track_children` keeps
    /// the children counts that removing leaves needs.
    pub(crate) fn start_search<const D: usize>(
        &self,
        x0: &SVector<f64, NX>,
        termination: &Termination,
        root_point: &[f64; D],
        track_children: bool,
    ) -> SearchState<NX, NU, D> {
        let capacity = termination.node_capacity();
        let mut status = Vec::with_capacity(capacity);
        status.push(NodeStatus::Active);
        let children = track_children.then(|| {
            let mut c = Vec::with_capacity(capacity);
            c.push(0);
            c
        });
        let mut index = MetricIndex::new(self.settings.nearest, capacity);
        index.insert(0, root_point);
        let steps_cap = self.max_steps() as usize;
        SearchState {
            tree: Tree::with_root(*x0, capacity),
            status,
            children,
            index,
            counters: Counters::default(),
            schedule: self.settings.schedule(termination.max_iter),
            cand: Vec::with_capacity(steps_cap),
            chain: Vec::with_capacity(steps_cap),
            link: Vec::with_capacity(self.settings.goal_connection.unwrap_or(0) as usize),
        }
    }

    /// Most steps one random control is held for (`sst.max_steps`, else 1).
    pub(crate) fn max_steps(&self) -> u32 {
        if self.algorithm == PlannerAlgorithm::Sst {
            self.settings.sst_params().max_steps
        } else {
            1
        }
    }

    /// Step 1: the sampled state and depth, and whether it is the goal.
    #[inline]
    pub(crate) fn sample_state<R: Rng>(&self, rng: &mut R) -> (SVector<f64, NX>, f64) {
        let bias = self.settings.goal_bias;
        let to_goal = bias > 0.0 && rng.random::<f64>() < bias;
        let x = if to_goal {
            self.problem.goal
        } else {
            self.problem.state_box.sample(rng)
        };
        let n = f64::from(self.n_fixed());
        let t = match self.horizon {
            None => 0.0,
            Some(_) if to_goal => n,
            Some(_) => rng.random::<f64>() * n,
        };
        (x, t)
    }

    /// Step 3: extend node `near` towards the sample point `q` with the best of
    /// `controls_per_extension` random controls; the kept chain of steps is left in
    /// `search.chain` and its control returned (`None`: every candidate failed). Each
    /// colliding candidate counts in `rejected_collision`; an extension whose candidates all
    /// failed counts once more by the last failure that was not a collision (out of bounds or
    /// integration), as without obstacles.
    /// `point(x, depth, cost)` places a candidate's end for the distance to `q`.
    #[inline]
    pub(crate) fn extend<const D: usize, R: Rng>(
        &self,
        search: &mut SearchState<NX, NU, D>,
        near: usize,
        q: &[f64; D],
        best_cost: f64,
        rng: &mut R,
        point: impl Fn(&SVector<f64, NX>, f64, f64) -> [f64; D],
    ) -> Option<SVector<f64, NU>> {
        let problem = &self.problem;
        let k_controls = self.settings.controls_per_extension;
        let max_steps = self.max_steps();
        let n_fixed = self.n_fixed();
        let parent = *search.tree.node(near);
        let p = search.schedule.p(search.tree.len());
        let mut kept: Option<(f64, SVector<f64, NU>)> = None;
        let mut failed: Option<Rejection> = None;
        for _ in 0..k_controls {
            let (u, _) = self.sampler.sample(p, rng);
            let steps = if max_steps > 1 {
                rng.random_range(1..=max_steps)
            } else {
                1
            };
            let steps = steps.min(n_fixed.saturating_sub(parent.depth));
            search.cand.clear();
            let (mut x, mut s) = (parent.x, parent.cost);
            let mut ok = true;
            for j in 0..steps {
                // Every step of a multi-step edge is checked, its intermediate knots too.
                match self.stepper.step(&x, s, &u) {
                    Ok((xn, sn)) => {
                        (x, s) = (xn, sn);
                        search.cand.push((x, s));
                    }
                    Err(Rejection::Collision) => {
                        ok = false;
                        search.counters.rejected_collision += 1;
                        break;
                    }
                    Err(why) => {
                        ok = false;
                        failed = Some(why);
                        break;
                    }
                }
                // A multi-step edge ends at an improving goal node.
                let depth = parent.depth + j + 1;
                if steps > 1
                    && s < best_cost
                    && problem.goal_reached(&x)
                    && self.horizon.is_none_or(|n| depth == n)
                {
                    break;
                }
            }
            if !ok {
                continue;
            }
            let d = if k_controls == 1 {
                0.0
            } else {
                let depth = f64::from(parent.depth) + search.cand.len() as f64;
                dist2(&point(&x, depth, s), q)
            };
            if kept.is_none_or(|(dk, _)| d < dk) {
                kept = Some((d, u));
                std::mem::swap(&mut search.cand, &mut search.chain);
            }
        }
        let Some((_, u)) = kept else {
            if let Some(why) = failed {
                search.counters.reject(why);
            }
            return None;
        };
        Some(u)
    }

    /// Step 4: the kept chain below a node at `parent_depth`, unless it is pruned (counted):
    /// the last step of a fixed horizon outside the goal ball, a child that cannot reach the
    /// ball in the steps left, with `bound` one whose cost plus that bound cannot beat
    /// `best_cost`, or an exact duplicate of an indexed point. `point(x, depth, cost)` is
    /// where the child would be indexed.
    #[inline]
    pub(crate) fn admit<const D: usize>(
        &self,
        search: &mut SearchState<NX, NU, D>,
        parent_depth: u32,
        best_cost: f64,
        bound: bool,
        point: impl Fn(&SVector<f64, NX>, f64, f64) -> [f64; D],
    ) -> Option<Admitted<NX, D>> {
        let (x, cost) = *search.chain.last().expect("at least one step");
        let depth = parent_depth + search.chain.len() as u32;
        let at_end = depth >= self.n_fixed();
        let goal = self.problem.goal_reached(&x) && self.horizon.is_none_or(|n| depth == n);
        let improves = goal && cost < best_cost;
        if at_end && !goal {
            search.counters.pruned += 1;
            return None;
        }
        let h = self.bound_at(&x, depth);
        if h == f64::INFINITY || (bound && cost + h >= best_cost) {
            search.counters.pruned += 1;
            return None;
        }
        let point = point(&x, f64::from(depth), cost);
        if !at_end && search.index.contains(&point) {
            // An exact duplicate (a sibling under the same integer control, a child at an
            // equilibrium): it adds nothing.
            search.counters.pruned += 1;
            return None;
        }
        Some(Admitted {
            x,
            cost,
            depth,
            at_end,
            goal,
            improves,
            point,
        })
    }

    /// Step 5: add the kept chain below `near` with control `u`; an admitted child that is
    /// not at the fixed horizon's end joins the index. Its index.
    pub(crate) fn add<const D: usize, O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut SearchState<NX, NU, D>,
        near: usize,
        iteration: usize,
        u: SVector<f64, NU>,
        child: &Admitted<NX, D>,
        observer: &mut O,
    ) -> usize {
        let chain = std::mem::take(&mut search.chain);
        let new = search.add_chain(
            near,
            iteration,
            chain.iter().map(|&(x, s)| (x, s, u)),
            observer,
        );
        search.chain = chain;
        if !child.at_end {
            search.status[new] = NodeStatus::Active;
            search.index.insert(new as u32, &child.point);
        }
        new
    }

    /// Step 6 and the step's outcome: the new node `new` improves the best path, or the
    /// goal connection from it (see the module docs) does, or neither.
    pub(crate) fn conclude<const D: usize, O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut SearchState<NX, NU, D>,
        new: usize,
        child: &Admitted<NX, D>,
        it: crate::executor::Iteration,
        observer: &mut O,
    ) -> crate::planner::Step {
        use crate::planner::Step;
        if child.improves {
            return Step::Improved {
                node: new,
                connected_steps: 0,
            };
        }
        match self.connect(search, new, child, it.best_cost, it.index, observer) {
            Some((node, connected_steps)) => Step::Improved {
                node,
                connected_steps,
            },
            None => Step::Continue,
        }
    }

    /// The goal connection from the new node `new`; the end node of an added connection
    /// and its number of steps.
    fn connect<const D: usize, O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut SearchState<NX, NU, D>,
        new: usize,
        child: &Admitted<NX, D>,
        best_cost: f64,
        iteration: usize,
        observer: &mut O,
    ) -> Option<(usize, usize)> {
        let steer = self.steer.as_ref()?;
        if child.at_end || child.goal {
            return None;
        }
        let (m_lo, m_hi) = match self.horizon {
            Some(n) => (n - child.depth, (n - child.depth).min(steer.max_steps())),
            None => (1, steer.max_steps()),
        };
        let mut pick: Option<Connection<NX>> = None;
        for m in m_lo..=m_hi {
            let budget = pick.map_or(best_cost - child.cost, |b| b.cost());
            if let Some(c) = steer.connect(&child.x, m, budget) {
                pick = Some(c);
            }
        }
        let c = pick?;
        let mut link = std::mem::take(&mut search.link);
        link.clear();
        let (mut x, mut s) = (child.x, child.cost);
        for j in 0..c.steps {
            let u = steer.control(&c, j);
            match self.stepper.step(&x, s, &u) {
                Ok((xn, sn)) => {
                    (x, s) = (xn, sn);
                    link.push((x, s, u));
                }
                Err(why) => {
                    if why == Rejection::Collision {
                        search.counters.rejected_collision += 1;
                    }
                    break;
                }
            }
        }
        let added =
            (link.len() == c.steps as usize && self.problem.goal_reached(&x) && s < best_cost)
                .then(|| {
                    let end = search.add_chain(new, iteration, link.iter().copied(), observer);
                    (end, link.len())
                });
        search.link = link;
        added
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use ocp::Oscillator;

    fn problem() -> Problem<2, 1, Oscillator> {
        crate::steer::tests::problem(2.0)
    }

    /// Along every path the paper's planner finds at a fixed horizon (no pruning by cost),
    /// cost so far plus the bound on the cost to go never exceeds the path's cost, and the
    /// goal is reachable from each of its nodes; with the energy cost and with a time weight
    /// (the bound then includes rho k dt).
    #[test]
    fn cost_to_go_is_admissible_along_real_paths() {
        for rho in [0.0, 1.0] {
            let mut p = problem();
            p.cost = p.cost.with_time_weight(rho);
            admissible_along_real_paths(&p);
        }
    }

    fn admissible_along_real_paths(p: &Problem<2, 1, Oscillator>) {
        let p = p.clone();
        let settings = PlannerSettings {
            goal_bias: 0.1,
            fixed_horizon: Some(1.8),
            time_weight: Some(5.0),
            ..PlannerSettings::default()
        };
        let planner = crate::PaperPlanner::new(&p, &settings).unwrap();
        let core = Core::new(&p, &settings, PlannerAlgorithm::Paper).unwrap();
        let energy_only = Problem {
            cost: p.cost.with_time_weight(0.0),
            ..p.clone()
        };
        let core0 = Core::new(&energy_only, &settings, PlannerAlgorithm::Paper).unwrap();
        assert_eq!(core.to_go.len(), 19);
        let mut checked = 0;
        let mut tight = 0.0_f64;
        let termination = Termination::iterations(20_000);
        for seed in 0..10 {
            let r = planner.plan(seed, &termination, &mut crate::NoObserver);
            let Some(best) = &r.best else { continue };
            assert_eq!(best.steps, 18);
            for (i, (x, s)) in best.states.iter().zip(&best.costs).enumerate() {
                let k = 18 - i as u32;
                let h = core.cost_to_go(x, k);
                assert!(h.is_finite(), "seed {seed}: node {i} deemed unreachable");
                // The time weight adds rho k dt (shrunk by 1e-9) to the energy bound.
                let (h0, rho_k) = (
                    core0.cost_to_go(x, k),
                    p.cost.time_cost(f64::from(k) * p.dt),
                );
                assert!(
                    (h - h0 - rho_k * (1.0 - 1e-9)).abs() <= 1e-12,
                    "seed {seed} node {i}: {h} against {h0} + {rho_k}"
                );
                assert!(
                    s + h <= best.cost + 1e-12,
                    "seed {seed} node {i}: {s} + {h} > {}",
                    best.cost
                );
                if i == 0 {
                    tight = tight.max(h / best.cost);
                }
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked} nodes checked");
        // The bound is not vacuous: from the start it is a good part of the path's cost.
        assert!(tight > 0.2, "h(x0) / J at most {tight}");

        // A state from which the ball is out of reach in one step.
        assert_eq!(core.cost_to_go(&Vector2::new(-1.0, -1.0), 1), f64::INFINITY);
        assert_eq!(core.cost_to_go(&p.goal, 0), 0.0);
    }
}
