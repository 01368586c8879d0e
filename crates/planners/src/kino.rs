//! What `krrt-star` and `kfmt-star` share: the validated [`KinoCore`] (problem, stepper,
//! exact steering, goal connection, costs) and the [`Graph`] of one run, whose vertices are
//! states joined by steered edges and may change parent (rewiring), with the crate's
//! append-only [`Tree`] materialised from it.
//!
//! Costs. The file's cost J = ∫ (rho + 1/2 u^T R u) dt is every vertex's `c`, accumulated
//! step by step by the problem's propagator along the edges, as every planner's tree does.
//! The search ranks vertices by `g`: with the file's rho > 0, g = c exactly (the steering
//! picks each edge's N by the same rho); with an energy-only file (rho = 0, no free-time
//! minimiser: the optimum drifts to the longest horizon) the steering needs a time weight,
//! `steering.time_weight` = rho_s, and g = c + rho_s t is the cost the tree optimises,
//! while `c`, the energy, is what is reported and compared with the references.
//!
//! Edges. An edge is the least-cost ZOH transfer of N <= `steering.max_steps` steps
//! ([`crate::steering::zoh`]); it is valid when its controls are inside the bounds (the
//! steering refuses the others, never clips) and each of its steps passes the [`Stepper`]
//! (state box at the knots, obstacles at the problem's checked instants), the rule of every
//! planner. Goal connections are the least-cost ZOH transfer into the goal ball (its
//! cheapest point, `steer.rs`), under the same rule.
//!
//! The run's tree. A vertex's edge is materialised as a chain of tree nodes (one per step)
//! when the vertex is added, so observers see the growth; a rewired vertex keeps its old
//! chain during the run (stale: the tree during a run is a log); a best path is
//! materialised afresh from the root when it improves, and [`KinoCore::outcome`] rebuilds
//! the final tree from the vertices, parents before children, with no stale chain.

use nalgebra::SVector;
use ocp::{IntegratorKind, Problem, System};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::error::PlanError;
use crate::executor::RESERVE_LIMIT;
use crate::index::MetricIndex;
use crate::observer::{Observer, PlannerEvent};
use crate::planner::{Counters, Outcome, Stepper};
use crate::result::Solution;
use crate::settings::{
    NearRule, PATH_BIAS_SCALES, PlannerAlgorithm, PlannerSettings, SteeringParams,
};
use crate::steer::{Connection, GoalSteer};
use crate::steering::{ZohEdge, ZohSteering};
use crate::tree::Tree;

/// `new` (validated against the problem), the accessors every shipped planner has, and
/// `plan`/`plan_from` through the [`crate::Executor`], for a kinodynamic planner type
/// `$name` holding a [`KinoCore`] as `core`.
macro_rules! kino_accessors {
    ($name:ident, $algorithm:expr) => {
        impl<const NX: usize, const NU: usize, S: System<NX, NU>> $name<NX, NU, S> {
            /// Validate `settings` against `problem` (a linear, controllable system with the
            /// exact integrator); build the steering, stepper and goal connection.
            pub fn new(
                problem: &Problem<NX, NU, S>,
                settings: &PlannerSettings,
            ) -> Result<Self, PlanError> {
                Ok(Self {
                    core: KinoCore::new(problem, settings, $algorithm)?,
                })
            }

            /// The problem being solved.
            pub fn problem(&self) -> &Problem<NX, NU, S> {
                &self.core.problem
            }

            /// The settings.
            pub fn settings(&self) -> &PlannerSettings {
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

            /// The exact steering the edges are made of.
            pub fn steering(&self) -> &crate::steering::ZohSteering<NX, NU> {
                &self.core.steer
            }

            /// Always `None`: a free horizon.
            pub fn horizon_steps(&self) -> Option<u32> {
                None
            }

            /// Plan from the problem's start `x0`.
            pub fn plan<O: Observer<NX, NU> + ?Sized>(
                &self,
                seed: u64,
                termination: &Termination,
                observer: &mut O,
            ) -> PlanResult<NX, NU> {
                self.plan_from(&self.core.problem.x0, seed, termination, observer)
            }

            /// Plan from another start.
            pub fn plan_from<O: Observer<NX, NU> + ?Sized>(
                &self,
                x0: &SVector<f64, NX>,
                seed: u64,
                termination: &Termination,
                observer: &mut O,
            ) -> PlanResult<NX, NU> {
                Executor::new(*termination).run(self, x0, seed, observer)
            }
        }
    };
}
pub(crate) use kino_accessors;

/// The [`crate::Planner`] items `krrt-star` and `kfmt-star` share, inside their `impl
/// Planner`: the run's tree and the final outcome, for a search holding its [`Graph`] as
/// `graph` and a planner holding its [`KinoCore`] as `core`.
macro_rules! kino_planner_common {
    () => {
        fn tree(search: &Self::Search) -> &Tree<NX, NU> {
            &search.graph.tree
        }

        fn finish(&self, search: Self::Search, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
            self.core.outcome(search.graph, best)
        }
    };
}
pub(crate) use kino_planner_common;

/// A vertex to add: at `x`, below `parent` by `edge`; a goal vertex (in the ball, never
/// extended nor indexed) or not.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewVertex<const NX: usize> {
    pub(crate) parent: u32,
    pub(crate) x: SVector<f64, NX>,
    pub(crate) edge: Edge<NX>,
    pub(crate) goal: bool,
}

/// No vertex.
pub(crate) const NONE: u32 = u32::MAX;

/// Scratch of cost-to-go near queries: a point may lie in the boxes of several N, and its
/// entry keeps the least cost (`seen[i]` is the query that last saw item i, `pos[i]` its
/// entry). Reserved up front; grows only with the items.
#[derive(Debug, Clone, Default)]
pub(crate) struct NearScratch {
    seen: Vec<u32>,
    pos: Vec<u32>,
    query: u32,
}

impl NearScratch {
    /// Room for items below `capacity`.
    pub(crate) fn with_capacity(capacity: usize) -> Self {
        Self {
            seen: Vec::with_capacity(capacity),
            pos: Vec::with_capacity(capacity),
            query: 0,
        }
    }

    /// Start a query: a fresh stamp.
    fn next_query(&mut self) -> u32 {
        self.query = self.query.wrapping_add(1);
        if self.query == 0 {
            self.seen.fill(0);
            self.query = 1;
        }
        self.query
    }
}

/// The validated core of a kinodynamic planner.
#[derive(Debug, Clone)]
pub(crate) struct KinoCore<const NX: usize, const NU: usize, S: System<NX, NU>> {
    pub(crate) problem: Problem<NX, NU, S>,
    pub(crate) stepper: Stepper<NX, NU, S>,
    pub(crate) steer: ZohSteering<NX, NU>,
    goal: GoalSteer<NX, NU>,
    pub(crate) settings: PlannerSettings,
    pub(crate) params: SteeringParams,
    /// (rho_s - rho) dt: what g adds to c per step.
    extra_per_step: f64,
}

/// A steered edge: its steps, its multiplier (the controls, see [`ZohSteering::control`]),
/// its file cost `c` (the propagator's accumulated s) and its search cost `g`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Edge<const NX: usize> {
    pub(crate) steps: u32,
    pub(crate) lam: SVector<f64, NX>,
    pub(crate) c: f64,
    pub(crate) g: f64,
}

/// A state of the graph.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Vertex<const NX: usize> {
    pub(crate) x: SVector<f64, NX>,
    /// Search cost from the root.
    pub(crate) g: f64,
    /// File cost from the root.
    pub(crate) c: f64,
    /// Steps from the root.
    pub(crate) depth: u32,
    pub(crate) parent: u32,
    /// The edge from the parent (meaningless for the root).
    pub(crate) edge: Edge<NX>,
    first_child: u32,
    next_sibling: u32,
    /// Its node in the run's tree.
    mat: u32,
}

/// The graph of one run: vertices, the index of the extendable ones, the run's tree, the
/// goal vertices and scratch buffers (reserved up front).
#[derive(Debug)]
pub(crate) struct Graph<const NX: usize, const NU: usize> {
    pub(crate) v: Vec<Vertex<NX>>,
    pub(crate) index: MetricIndex<NX>,
    pub(crate) tree: Tree<NX, NU>,
    pub(crate) counters: Counters,
    /// Goal vertices, in order of addition.
    goals: Vec<u32>,
    /// The goal vertex of the best path reported, and its file cost then.
    best_goal: u32,
    best_c: f64,
    /// The steps (x, s from the edge's start, u) of the edge last simulated.
    pub(crate) chain: Vec<(SVector<f64, NX>, f64, SVector<f64, NU>)>,
    /// Near queries: (squared distance, vertex), and the last radius^2 that sufficed.
    pub(crate) near: Vec<(f64, u32)>,
    pub(crate) near_r2: f64,
    /// The radius the last forward (rewire) query needed, and the cost-to-go scratch.
    pub(crate) near_r2_forward: f64,
    pub(crate) scratch: NearScratch,
    /// Walks of paths and subtrees.
    stack: Vec<u32>,
    /// Whether the root's goal connection was tried.
    root_tried: bool,
}

impl<const NX: usize, const NU: usize> Graph<NX, NU> {
    /// The number of extendable (indexed) vertices.
    pub(crate) fn indexed(&self) -> usize {
        self.v.len() - self.goals.len()
    }

    /// The least search cost of a goal vertex (+inf before the first): no vertex at least
    /// this costly can lead to a cheaper path.
    pub(crate) fn best_goal_g(&self) -> f64 {
        self.goals
            .iter()
            .map(|&i| self.v[i as usize].g)
            .fold(f64::INFINITY, f64::min)
    }
}

/// Point of a state in the index.
#[inline]
pub(crate) fn point<const NX: usize>(x: &SVector<f64, NX>) -> [f64; NX] {
    let mut p = [0.0; NX];
    for i in 0..NX {
        p[i] = x[i];
    }
    p
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> KinoCore<NX, NU, S> {
    /// Validate `settings` for `algorithm` against `problem` and build the steering: an
    /// error naming the planner and the reason unless the system is linear, controllable in
    /// `steering.max_steps` steps and integrated exactly, and unless the steering's time
    /// weight is stated where the file's cost is energy alone.
    pub(crate) fn new(
        problem: &Problem<NX, NU, S>,
        settings: &PlannerSettings,
        algorithm: PlannerAlgorithm,
    ) -> Result<Self, PlanError> {
        settings.validate(algorithm)?;
        let name = algorithm.name();
        let params = settings.steering_params();
        let refuse = |reason: String| PlanError::InvalidConfig {
            field: "algorithm",
            reason: format!("`{name}` cannot plan this problem: {reason}"),
        };
        if problem.system.linear_form().is_none() {
            return Err(refuse(
                crate::steering::SteerError::NotLinear(problem.system.name()).to_string(),
            ));
        }
        if problem.integrator != IntegratorKind::Exact {
            return Err(refuse(format!(
                "its edges are exact zero-order-hold transfers, so it needs the exact \
                 integrator ([integrator] kind = \"exact\"), not `{}`",
                problem.integrator.name()
            )));
        }
        let rho = problem.cost.time_weight();
        let rho_s = match (rho > 0.0, params.time_weight) {
            (true, None) => rho,
            (true, Some(_)) => {
                return Err(PlanError::InvalidConfig {
                    field: "steering.time_weight",
                    reason: format!(
                        "applies only to an energy-only cost: the problem's time_weight = {rho} \
                         is the steering's (the tree's cost is the file's)"
                    ),
                });
            }
            (false, Some(rho_s)) => rho_s,
            (false, None) => {
                return Err(PlanError::InvalidConfig {
                    field: "steering.time_weight",
                    reason: format!(
                        "is required by `{name}` here: the problem's cost is energy alone \
                         (time_weight = 0), whose free-time optimum drifts to the longest \
                         horizon, so the steering needs a time weight rho > 0 to choose each \
                         edge's number of steps"
                    ),
                });
            }
        };
        let mut steering_problem = problem.clone();
        steering_problem.cost = problem.cost.with_time_weight(rho_s);
        let steer = ZohSteering::new(&steering_problem, rho_s, params.max_steps)
            .map_err(|e| refuse(e.to_string()))?;
        let goal = GoalSteer::new(&steering_problem, params.max_steps)
            .ok_or_else(|| refuse("the system is not linear".into()))?;
        let stepper = Stepper::new(problem)?;
        Ok(Self {
            problem: problem.clone(),
            stepper,
            steer,
            goal,
            settings: *settings,
            params,
            extra_per_step: (rho_s - rho) * problem.dt,
        })
    }

    /// A graph holding the root at `x0`, reserved for `vertices` vertices.
    pub(crate) fn start_graph(&self, x0: &SVector<f64, NX>, vertices: usize) -> Graph<NX, NU> {
        let vertices = vertices.clamp(1, RESERVE_LIMIT);
        // Edges are a few steps long; beyond this the run's tree grows by doubling.
        let nodes = vertices.saturating_mul(4).min(RESERVE_LIMIT);
        let mut v = Vec::with_capacity(vertices + 1);
        v.push(Vertex {
            x: *x0,
            g: 0.0,
            c: 0.0,
            depth: 0,
            parent: NONE,
            edge: Edge {
                steps: 0,
                lam: SVector::zeros(),
                c: 0.0,
                g: 0.0,
            },
            first_child: NONE,
            next_sibling: NONE,
            mat: 0,
        });
        let mut index = MetricIndex::new(self.settings.nearest, vertices);
        index.insert(0, &point(x0));
        Graph {
            v,
            index,
            tree: Tree::with_root(*x0, nodes),
            counters: Counters::default(),
            goals: Vec::with_capacity(64),
            best_goal: NONE,
            best_c: f64::INFINITY,
            chain: Vec::with_capacity(self.params.max_steps as usize),
            near: Vec::with_capacity(vertices + 1),
            near_r2: self.initial_r2(),
            near_r2_forward: self.initial_r2(),
            scratch: NearScratch::with_capacity(vertices + 1),
            stack: Vec::with_capacity(vertices + 1),
            root_tried: false,
        }
    }

    /// The first radius^2 of a k-nearest query: a sixteenth of the state box's diagonal^2.
    pub(crate) fn initial_r2(&self) -> f64 {
        self.problem.state_box.extent().norm_squared() / 16.0
    }

    /// k_n = ceil(k ln n) for `n` indexed states (at least 1).
    #[inline]
    pub(crate) fn near_count(&self, n: usize) -> usize {
        ((self.params.k * (n.max(2) as f64).ln()).ceil() as usize).max(1)
    }

    /// The candidates near `q` among the `n` states of `index`, into `near` as (key, item),
    /// by `steering.near`: with [`NearRule::Euclidean`] the k_n nearest (key: squared
    /// distance), or those within r_n with `steering.radius`, the exact steering cost then
    /// pricing each; with [`NearRule::CostToGo`] see [`Self::near_by_cost`] (`forward`,
    /// `cap` and `scratch` apply to it alone). `r2` is the radius (squared, or of cost) the
    /// last query needed, adapted here (the k-d tree answers radius and box queries without
    /// allocating; k nearest are found by growing the radius).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn near(
        &self,
        index: &MetricIndex<NX>,
        q: &SVector<f64, NX>,
        n: usize,
        near: &mut Vec<(f64, u32)>,
        r2: &mut f64,
        forward: bool,
        cap: f64,
        scratch: &mut NearScratch,
    ) {
        if self.params.near == NearRule::CostToGo {
            self.near_by_cost(index, q, n, near, r2, forward, cap, scratch);
            return;
        }
        let p = point(q);
        near.clear();
        if let Some(gamma) = self.params.radius {
            let nf = n.max(2) as f64;
            let r = gamma * (nf.ln() / nf).powf(1.0 / NX as f64);
            index.within(&p, r * r, |i, d2| near.push((d2, i)));
            return;
        }
        let k = self.near_count(n).min(n);
        let diag2 = self.problem.state_box.extent().norm_squared() * 4.0;
        let mut r = *r2;
        loop {
            near.clear();
            index.within(&p, r, |i, d2| near.push((d2, i)));
            if near.len() >= k || r >= diag2 {
                break;
            }
            r *= 4.0;
        }
        // Aim the next query at a few times k candidates.
        *r2 = if near.len() > 8 * k { r * 0.5 } else { r };
        if near.len() > k {
            near.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            near.truncate(k);
        }
    }

    /// The k_n states of `index` cheapest to steer to from `q` (`forward`: rewire, FMT*'s
    /// wave) or from to `q` (choose-parent, FMT*'s candidate parents), by the steering cost
    /// rho N dt + energy with the control bounds ignored (a lower bound of the edge's cost,
    /// the key in `near`), among the `n` in `index`. The cost-to-go ball of radius r is the
    /// union over N of ellipsoids, each inside a box ([`ZohSteering::reach_boxes`]) the k-d
    /// tree visits; r starts at the last query's (`radius`), doubles until the ball holds
    /// k_n states or r reaches `cap` (a cost beyond which no candidate can help), and is
    /// halved for the next query when it held far more than k_n.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn near_by_cost(
        &self,
        index: &MetricIndex<NX>,
        q: &SVector<f64, NX>,
        n: usize,
        near: &mut Vec<(f64, u32)>,
        radius: &mut f64,
        forward: bool,
        cap: f64,
        scratch: &mut NearScratch,
    ) {
        let k = self.near_count(n).min(n);
        // Below rho N_min dt no edge exists.
        let floor = 1.5 * self.steer.lower_bound() + f64::EPSILON;
        let mut r = radius.max(floor);
        for _ in 0..64 {
            self.within_cost(index, q, r, forward, near, scratch);
            if near.len() >= k || r >= cap {
                break;
            }
            r *= 2.0;
        }
        *radius = if near.len() > 8 * k { 0.5 * r } else { r };
        if near.len() > k {
            near.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            near.truncate(k);
        }
    }

    /// Every state of `index` within steering cost `r` of `q` (from `q` if `forward`, else
    /// to it; the control bounds ignored), into `near` as (cost, item), in the k-d tree's
    /// order: the cost-to-go ball, symmetric in that y is within r of x forward exactly
    /// when x is within r of y backward.
    pub(crate) fn within_cost(
        &self,
        index: &MetricIndex<NX>,
        q: &SVector<f64, NX>,
        r: f64,
        forward: bool,
        near: &mut Vec<(f64, u32)>,
        scratch: &mut NearScratch,
    ) {
        near.clear();
        let stamp = scratch.next_query();
        let NearScratch { seen, pos, .. } = scratch;
        self.steer.reach_boxes(q, r, forward, |m, lo, hi| {
            index.in_box(&point(lo), &point(hi), |i, p| {
                let y = SVector::<f64, NX>::from_fn(|j, _| p[j]);
                let c = if forward {
                    self.steer.cost_at(q, &y, m)
                } else {
                    self.steer.cost_at(&y, q, m)
                };
                if c > r {
                    return;
                }
                let iu = i as usize;
                if iu >= seen.len() {
                    seen.resize(iu + 1, 0);
                    pos.resize(iu + 1, 0);
                }
                if seen[iu] == stamp {
                    let e = &mut near[pos[iu] as usize];
                    e.0 = e.0.min(c);
                } else {
                    seen[iu] = stamp;
                    pos[iu] = near.len() as u32;
                    near.push((c, i));
                }
            });
        });
    }

    /// A state sample: with probability `steering.path_bias` (once `knots`, the best path's
    /// states, holds more than the root) near a knot of the best path (see
    /// [`PATH_BIAS_SCALES`]; it may leave the state box: the caller refuses it), else
    /// uniform in the state box. Random numbers: the bias coin (only if path_bias > 0 and
    /// there is a path), then the knot, the scale and NX offsets, or NX for a uniform state.
    pub(crate) fn sample_state(
        &self,
        knots: &[SVector<f64, NX>],
        rng: &mut ChaCha8Rng,
    ) -> SVector<f64, NX> {
        let bias = self.params.path_bias();
        let b = &self.problem.state_box;
        if bias > 0.0 && knots.len() > 1 && rng.random::<f64>() < bias {
            let k = rng.random_range(1..knots.len());
            let (lo, hi) = PATH_BIAS_SCALES;
            let s = lo * (hi / lo).powf(rng.random::<f64>());
            let ext = b.extent();
            let c = knots[k];
            return SVector::from_fn(|i, _| c[i] + s * ext[i] * (2.0 * rng.random::<f64>() - 1.0));
        }
        b.sample(rng)
    }

    /// The states of the best path of `graph` (root first) into `knots`, or none before the
    /// first path (knots are kept only when `steering.path_bias` > 0).
    pub(crate) fn best_knots(&self, graph: &Graph<NX, NU>, knots: &mut Vec<SVector<f64, NX>>) {
        knots.clear();
        if self.params.path_bias() == 0.0 || graph.best_goal == NONE {
            return;
        }
        let mut i = Some(graph.v[graph.best_goal as usize].mat as usize);
        while let Some(j) = i {
            let node = graph.tree.node(j);
            knots.push(node.x);
            i = node.parent();
        }
        knots.reverse();
    }

    /// Simulate `edge` (steps, lam) from `x` through the stepper, its steps into
    /// `graph.chain` (s from 0): the end state and the edge's file cost, or why a step failed
    /// (counted).
    pub(crate) fn simulate(
        &self,
        graph: &mut Graph<NX, NU>,
        x: &SVector<f64, NX>,
        steps: u32,
        lam: &SVector<f64, NX>,
    ) -> Option<(SVector<f64, NX>, f64)> {
        let e = ZohEdge {
            steps,
            lam: *lam,
            energy: 0.0,
            cost: 0.0,
        };
        graph.chain.clear();
        let (mut xs, mut s) = (*x, 0.0);
        for j in 0..steps {
            let u = self.steer.control(&e, j);
            match self.stepper.step(&xs, s, &u) {
                Ok((xn, sn)) => {
                    (xs, s) = (xn, sn);
                    graph.chain.push((xs, s, u));
                }
                Err(why) => {
                    graph.counters.reject(why);
                    return None;
                }
            }
        }
        Some((xs, s))
    }

    /// The edge of `steps` and `lam` whose simulation cost `c`.
    #[inline]
    pub(crate) fn edge(&self, steps: u32, lam: SVector<f64, NX>, c: f64) -> Edge<NX> {
        Edge {
            steps,
            lam,
            c,
            g: c + self.extra_per_step * f64::from(steps),
        }
    }

    /// The cheapest valid steered edge from vertex `from` to `y` whose search cost is below
    /// `budget` (its steps left in `graph.chain`): the end state and the edge.
    pub(crate) fn steer_from(
        &self,
        graph: &mut Graph<NX, NU>,
        from: u32,
        y: &SVector<f64, NX>,
        budget: f64,
    ) -> Option<(SVector<f64, NX>, Edge<NX>)> {
        let x = graph.v[from as usize].x;
        let e = self.steer.steer(&x, y, budget)?;
        let (end, c) = self.simulate(graph, &x, e.steps, &e.lam)?;
        Some((end, self.edge(e.steps, e.lam, c)))
    }

    /// Add vertex at `x` below `parent` by `edge` (whose steps are in `graph.chain`),
    /// indexed unless it is a goal vertex; its chain joins the run's tree (the observer sees
    /// each node). Its index.
    pub(crate) fn add_vertex<O: Observer<NX, NU> + ?Sized>(
        &self,
        graph: &mut Graph<NX, NU>,
        new: NewVertex<NX>,
        iteration: usize,
        observer: &mut O,
    ) -> u32 {
        let NewVertex {
            parent,
            x,
            edge,
            goal,
        } = new;
        let id = graph.v.len() as u32;
        let p = graph.v[parent as usize];
        let mut prev = p.mat as usize;
        let base = graph.tree.node(prev).cost;
        for k in 0..graph.chain.len() {
            let (xs, s, u) = graph.chain[k];
            let i = graph.tree.add_child(prev, xs, base + s, u);
            observer.observe(&PlannerEvent::NodeAdded {
                iteration,
                index: i,
                node: graph.tree.node(i),
                parent: graph.tree.node(prev),
            });
            prev = i;
        }
        graph.v.push(Vertex {
            x,
            g: p.g + edge.g,
            c: p.c + edge.c,
            depth: p.depth + edge.steps,
            parent,
            edge,
            first_child: NONE,
            next_sibling: p.first_child,
            mat: prev as u32,
        });
        graph.v[parent as usize].first_child = id;
        if goal {
            graph.goals.push(id);
        } else {
            graph.index.insert(id, &point(&x));
        }
        id
    }

    /// Vertex `w` gets parent `parent` by `edge`; the costs and depths of its subtree follow.
    pub(crate) fn reparent(&self, graph: &mut Graph<NX, NU>, w: u32, parent: u32, edge: Edge<NX>) {
        let old = graph.v[w as usize].parent;
        // Unlink from the old parent's children.
        let next = graph.v[w as usize].next_sibling;
        if graph.v[old as usize].first_child == w {
            graph.v[old as usize].first_child = next;
        } else {
            let mut c = graph.v[old as usize].first_child;
            while c != NONE {
                let n = graph.v[c as usize].next_sibling;
                if n == w {
                    graph.v[c as usize].next_sibling = next;
                    break;
                }
                c = n;
            }
        }
        let p = graph.v[parent as usize];
        {
            let vw = &mut graph.v[w as usize];
            vw.parent = parent;
            vw.edge = edge;
            vw.next_sibling = p.first_child;
        }
        graph.v[parent as usize].first_child = w;
        // Cost propagation, parents before children.
        graph.stack.clear();
        graph.stack.push(w);
        while let Some(i) = graph.stack.pop() {
            let pi = graph.v[i as usize].parent as usize;
            let (pg, pc, pd) = (graph.v[pi].g, graph.v[pi].c, graph.v[pi].depth);
            let vi = &mut graph.v[i as usize];
            vi.g = pg + vi.edge.g;
            vi.c = pc + vi.edge.c;
            vi.depth = pd + vi.edge.steps;
            let mut c = vi.first_child;
            while c != NONE {
                graph.stack.push(c);
                c = graph.v[c as usize].next_sibling;
            }
        }
    }

    /// The least-cost goal connection from vertex `from` (m <= `steering.max_steps` steps,
    /// into the ball's cheapest point) whose search cost beats every goal vertex's and whose
    /// file cost beats `best_cost`; added as a goal vertex if every step is valid and it
    /// ends in the ball.
    pub(crate) fn connect_goal<O: Observer<NX, NU> + ?Sized>(
        &self,
        graph: &mut Graph<NX, NU>,
        from: u32,
        best_cost: f64,
        iteration: usize,
        observer: &mut O,
    ) {
        let v = graph.v[from as usize];
        let best_g = graph.best_goal_g();
        let mut pick: Option<Connection<NX>> = None;
        for m in 1..=self.goal.max_steps() {
            let budget = pick.map_or(best_g - v.g, |b| b.cost());
            if let Some(c) = self.goal.connect(&v.x, m, budget) {
                pick = Some(c);
            }
        }
        let Some(c) = pick else {
            return;
        };
        let Some((end, cost)) = self.simulate(graph, &v.x, c.steps, &c.lam) else {
            return;
        };
        if !self.problem.goal_reached(&end) || v.c + cost >= best_cost {
            return;
        }
        let edge = self.edge(c.steps, c.lam, cost);
        let goal = NewVertex {
            parent: from,
            x: end,
            edge,
            goal: true,
        };
        self.add_vertex(graph, goal, iteration, observer);
    }

    /// A lower bound on the search cost of every path from the root through `x` into the
    /// goal ball (obstacles and control bounds ignored: the least ZOH transfer root -> x
    /// plus the least x -> ball, each over N <= `steering.max_steps` or what a longer one
    /// pays for its time); `budget` or more once it reaches `budget`. Informed sampling: a
    /// sample at least as costly as the best goal vertex cannot improve the best path.
    /// (Transfers of fewer steps than the controllability index reach only a proper
    /// subspace; states drawn from a density are in it with probability 0.)
    pub(crate) fn informed_bound(
        &self,
        graph: &Graph<NX, NU>,
        x: &SVector<f64, NX>,
        budget: f64,
    ) -> f64 {
        let x0 = graph.v[0].x;
        let to = self.steer.lower_bound_between(&x0, x, budget);
        if to >= budget {
            return to;
        }
        let rest = budget - to;
        let mut from = rest
            .min(self.steer.time_weight() * f64::from(self.goal.max_steps() + 1) * self.problem.dt);
        for m in 1..=self.goal.max_steps() {
            if let Some(c) = self.goal.connect_unbounded(x, m, from) {
                from = from.min(c.cost());
            }
        }
        to + from
    }

    /// The goal connection from the root, once per run (at its first iteration): the step's
    /// outcome if it made a path (the iteration then does nothing else).
    pub(crate) fn connect_root<O: Observer<NX, NU> + ?Sized>(
        &self,
        graph: &mut Graph<NX, NU>,
        best_cost: f64,
        iteration: usize,
        observer: &mut O,
    ) -> Option<crate::planner::Step> {
        if graph.root_tried {
            return None;
        }
        graph.root_tried = true;
        self.connect_goal(graph, 0, best_cost, iteration, observer);
        self.improvement(graph)
            .map(|(node, connected_steps)| crate::planner::Step::Improved {
                node,
                connected_steps,
            })
    }

    /// The goal vertex of least file cost, if it is cheaper than the best path reported; its
    /// path is then materialised from the root of the run's tree: (tree node, steps of its
    /// goal connection).
    pub(crate) fn improvement(&self, graph: &mut Graph<NX, NU>) -> Option<(usize, usize)> {
        let best = graph
            .goals
            .iter()
            .copied()
            .min_by(|&a, &b| graph.v[a as usize].c.total_cmp(&graph.v[b as usize].c))?;
        let c = graph.v[best as usize].c;
        if c >= graph.best_c {
            return None;
        }
        graph.best_c = c;
        graph.best_goal = best;
        // Materialise the path: vertices root -> goal, each edge re-simulated from the
        // node before it (the edges were checked when they were made).
        graph.stack.clear();
        let mut i = best;
        while i != 0 {
            graph.stack.push(i);
            i = graph.v[i as usize].parent;
        }
        let mut prev = 0usize;
        while let Some(i) = graph.stack.pop() {
            let vi = graph.v[i as usize];
            prev = self.append_edge(&mut graph.tree, prev, &vi.edge);
            graph.v[i as usize].mat = prev as u32;
        }
        Some((prev, graph.v[best as usize].edge.steps as usize))
    }

    /// Append `edge`'s steps below tree node `from` (re-simulated by the propagator); the
    /// last node.
    fn append_edge(&self, tree: &mut Tree<NX, NU>, from: usize, edge: &Edge<NX>) -> usize {
        let e = ZohEdge {
            steps: edge.steps,
            lam: edge.lam,
            energy: 0.0,
            cost: 0.0,
        };
        let mut prev = from;
        for j in 0..edge.steps {
            let n = tree.node(prev);
            let u = self.steer.control(&e, j);
            let Ok((x, s)) = self.stepper.propagator().step(&n.x, n.cost, &u) else {
                break;
            };
            prev = tree.add_child(prev, x, s, u);
        }
        prev
    }

    /// The final tree, rebuilt from the vertices (parents before children, every edge
    /// re-simulated from its parent's node), the best path's end renumbered.
    pub(crate) fn outcome(
        &self,
        mut graph: Graph<NX, NU>,
        best: Option<Solution<NX, NU>>,
    ) -> Outcome<NX, NU> {
        let steps: usize = graph.v.iter().skip(1).map(|v| v.edge.steps as usize).sum();
        let mut tree = Tree::with_root(graph.v[0].x, steps + 1);
        let mut map = vec![0u32; graph.v.len()];
        graph.stack.clear();
        graph.stack.push(0);
        while let Some(i) = graph.stack.pop() {
            let vi = graph.v[i as usize];
            if i != 0 {
                map[i as usize] =
                    self.append_edge(&mut tree, map[vi.parent as usize] as usize, &vi.edge) as u32;
            }
            let mut c = vi.first_child;
            while c != NONE {
                graph.stack.push(c);
                c = graph.v[c as usize].next_sibling;
            }
        }
        let best = best.map(|mut b| {
            if graph.best_goal != NONE {
                b.node = map[graph.best_goal as usize] as usize;
            }
            b
        });
        Outcome {
            tree,
            best,
            counters: graph.counters,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::{NearRule, NearestKind};
    use nalgebra::Vector2;
    use rand::SeedableRng;

    /// The cost-to-go near set is exactly the k_n states cheapest by the least cost over N
    /// (the brute force over every state and N), forward and backward, whatever radius the
    /// last query left; and within_cost's ball is symmetric.
    #[test]
    fn cost_to_go_near_sets_are_the_k_cheapest() {
        let mut p = crate::steer::tests::problem(100.0);
        p.cost = p.cost.with_time_weight(1.0);
        let settings = PlannerSettings {
            steering: Some(SteeringParams {
                max_steps: 25,
                k: 3.0,
                near: NearRule::CostToGo,
                ..SteeringParams::default()
            }),
            ..PlannerSettings::default()
        };
        let core = KinoCore::new(&p, &settings, PlannerAlgorithm::KrrtStar).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let states: Vec<SVector<f64, 2>> = (0..400).map(|_| p.state_box.sample(&mut rng)).collect();
        let mut index = MetricIndex::new(NearestKind::KdTree, states.len());
        for (i, x) in states.iter().enumerate() {
            index.insert(i as u32, &point(x));
        }
        let least = |x: &SVector<f64, 2>, y: &SVector<f64, 2>| {
            (1..=25)
                .map(|n| core.steer.cost_at(x, y, n))
                .fold(f64::INFINITY, f64::min)
        };
        let (mut near, mut scratch, mut r) = (Vec::new(), NearScratch::default(), 0.01);
        for q in 0..60 {
            let x = states[q * 6];
            let forward = q % 2 == 0;
            core.near(
                &index,
                &x,
                states.len(),
                &mut near,
                &mut r,
                forward,
                f64::INFINITY,
                &mut scratch,
            );
            let mut got: Vec<(u64, u32)> = near.iter().map(|e| (e.0.to_bits(), e.1)).collect();
            got.sort_unstable_by(|a, b| {
                f64::from_bits(a.0)
                    .total_cmp(&f64::from_bits(b.0))
                    .then(a.1.cmp(&b.1))
            });
            let mut want: Vec<(f64, u32)> = states
                .iter()
                .enumerate()
                .map(|(i, y)| (if forward { least(&x, y) } else { least(y, &x) }, i as u32))
                .collect();
            want.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let k = core.near_count(states.len());
            assert_eq!(got.len(), k);
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(g.1, w.1, "query {q}");
                assert!((f64::from_bits(g.0) - w.0).abs() <= 1e-12 * w.0);
            }
            // Symmetry of the ball: y within r of x forward iff x within r of y backward.
            let radius = want[k].0;
            core.within_cost(&index, &x, radius, true, &mut near, &mut scratch);
            for &(_, j) in &near.clone() {
                core.within_cost(
                    &index,
                    &states[j as usize],
                    radius,
                    false,
                    &mut near,
                    &mut scratch,
                );
                assert!(near.iter().any(|e| e.1 == (q * 6) as u32));
            }
        }
        let _ = Vector2::<f64>::zeros();
    }
}
