//! The shared search loop of `ao-rrt`, `sst` and the paper's planner with its options
//! (goal bias, best of k controls, fixed horizon, goal connection).
//!
//! Nodes are compared in a metric space of dimension D = NX + extra: the state x, then
//! w_t t (t = depth dt) with a fixed horizon, then w_c c (the accumulated cost) for `ao-rrt`
//! and for `sst` with a `cost_weight`. D is a const generic chosen at run time from NX and
//! the extra coordinates (NX in 1..=6), so points are fixed-size arrays and the loop does not
//! allocate (see [`crate::kd`]).
//!
//! One iteration:
//! 1. sample: with probability `goal_bias` the goal (t = T with a fixed horizon), else x
//!    uniform in the state box (and t uniform in [0, T]); `ao-rrt` adds a cost c uniform in
//!    [0, c_best] (before the first solution [0, c_max], or, without `c_max`, no cost: the
//!    nearest node on (x, t) alone as in the paper);
//! 2. select: the nearest indexed node (`paper`, `ao-rrt`; with a fixed horizon on a linear
//!    system AO-RRT's cost coordinate is the cost so far plus the cost-to-go bound of
//!    [`Core::cost_to_go`]; with `heuristic = "incumbent-horizon"`, under a free horizon,
//!    it is the cost so far plus that bound at the best path's own N, N - depth steps on
//!    (the best cost where the ball is out of reach by then, the cost so far at depth >= N;
//!    the index is rebuilt at each improvement, and the heuristic never prunes); for `sst`
//!    the cheapest active (by cost plus the fixed horizon's bound) node within
//!    `selection_radius` of the sample, else the nearest;
//! 3. extend: `controls_per_extension` random controls from the mixed sampler, each held for
//!    one step (`sst`: 1..=`max_steps` steps), from the selected node; candidates leaving the
//!    state box or failing to integrate are dropped, the one nearest to the sample is kept;
//! 4. prune (`ao-rrt`, `sst`): a child whose cost plus an admissible lower bound on its cost
//!    to go is at least the best path's cost is dropped (the bound is 0 for a free horizon;
//!    for a fixed horizon on a linear system see [`Core::cost_to_go`], which also drops, for
//!    every algorithm, children that cannot reach the goal ball in the steps left); `sst` keeps it only if it is cheaper than its
//!    witness's representative (within `pruning_radius`; else it founds a new witness), the
//!    old representative leaves the active set and inactive leaves are removed, recursively;
//!    with a fixed horizon a child at depth N outside the goal ball is dropped, and so is an
//!    exact duplicate of an indexed point;
//! 5. add it; a goal node (at depth exactly N with a fixed horizon) cheaper than the best
//!    becomes the best, and nodes that can no longer beat it leave the index;
//! 6. goal connection (`goal_connection = M`, linear systems): from a new node that is not
//!    a goal node, the exact least-energy control sequence into the goal ball over m steps
//!    (m in 1..=M; with a fixed horizon only m = the steps left, if at most M) is computed
//!    (see `steer.rs`); the cheapest that stays within the control bounds and beats
//!    the best path is re-simulated with the propagator, and if it stays in the state box
//!    and ends in the ball its nodes join the tree (never extended) and it becomes the
//!    best. This is a steering function, not random controls: [`crate::Improvement`]
//!    records how many of the best path's last steps it drove.
//!
//! Random numbers per iteration, in order: the goal coin (only if `goal_bias` > 0), NX for x
//! (not for a goal sample), one for t (fixed horizon, not for a goal sample), one for c
//! (`ao-rrt` once costs are sampled), then per control the sampler's draws and (`sst` with
//! `max_steps` > 1) one for the number of steps. The goal connection draws none.

use std::cell::{Cell, RefCell};

use nalgebra::{SMatrix, SVector};
use ocp::integrator::ZeroOrderHold;
use ocp::spec::{PlannerAlgorithm, RankingHeuristic};
use ocp::{Problem, Propagator, RunningCost, System};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::PlannerConfig;
use crate::error::PlanError;
use crate::kd::{KdIndex, dist2};
use crate::observer::{Observer, PlannerEvent};
use crate::result::{Incumbent, PlanResult, Solution, StopReason};
use crate::sampler::MixedControlSampler;
use crate::steer::{Connection, GoalSteer};
use crate::tree::Tree;

/// Largest state dimension the metric spaces are instantiated for.
pub const MAX_STATE_DIM: usize = 6;

const NONE: u32 = u32::MAX;

/// Node in the nearest-neighbour index (extendable).
const ACTIVE: u8 = 0;
/// Out of the index (dominated, or cannot beat the best), still in the tree.
const INACTIVE: u8 = 1;
/// An intermediate node of a multi-step edge, or a node that is never extended.
const INTERNAL: u8 = 2;
/// Removed (SST's dominated leaves); dropped from the returned tree.
const DEAD: u8 = 3;

/// What every planner is built from: the problem, its propagator and sampler, the validated
/// configuration and the fixed horizon in steps.
#[derive(Debug, Clone)]
pub(crate) struct Core<const NX: usize, const NU: usize, S: System<NX, NU>> {
    pub(crate) problem: Problem<NX, NU, S>,
    pub(crate) propagator: Propagator<NX, NU, S>,
    pub(crate) sampler: MixedControlSampler<NU>,
    pub(crate) config: PlannerConfig,
    pub(crate) horizon: Option<u32>,
    /// With a fixed horizon and a linear system: per number of steps to go k = 0..=N, the
    /// data of [`Core::cost_to_go`].
    to_go: Vec<ToGo<NX>>,
    /// With `goal_connection`: the steering data (linear systems).
    steer: Option<GoalSteer<NX, NU>>,
}

/// Lower bounds after k more steps of the exact zero-order hold: x_k = A_d^k x + sum G_j u_j.
#[derive(Debug, Clone, Copy)]
struct ToGo<const NX: usize> {
    /// A_d^k.
    ad_k: SMatrix<f64, NX, NX>,
    /// dt / (2 lambda), lambda >= lambda_max(sum G_j R^-1 G_j^T): the energy to move x_k by d is at least
    /// this times d^2.
    energy_per_d2: f64,
    /// Per state axis, the largest displacement sum_j |G_j| |u|_max that k admissible
    /// controls can produce (the box of reachable displacements).
    reach: SVector<f64, NX>,
}

/// The `to_go` table of a fixed horizon of `n` steps (empty unless the system is linear and
/// the cost is control energy).
fn to_go_table<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n: u32,
) -> Vec<ToGo<NX>> {
    let (Some(lin), RunningCost::ControlEnergy { weights }) =
        (problem.system.linear_form(), problem.cost)
    else {
        return Vec::new();
    };
    let zoh = ZeroOrderHold::new(&lin.a, &lin.b, problem.dt);
    let r_inv = SMatrix::<f64, NU, NU>::from_diagonal(&weights.map(|w| 1.0 / w));
    let u_max = SVector::<f64, NU>::from_fn(|i, _| {
        problem.control_box.min[i]
            .abs()
            .max(problem.control_box.max[i].abs())
    });
    let mut table = Vec::with_capacity(n as usize + 1);
    let mut ad_k = SMatrix::<f64, NX, NX>::identity();
    let mut gram = SMatrix::<f64, NX, NX>::zeros();
    let mut reach = SVector::<f64, NX>::zeros();
    table.push(ToGo {
        ad_k,
        energy_per_d2: f64::INFINITY,
        reach,
    });
    for _ in 0..n {
        // G_j = A_d^j B_d for j = 0..k-1 (the order of the sum does not matter).
        let g = ad_k * zoh.bd;
        gram += g * r_inv * g.transpose();
        reach += g.abs() * u_max;
        ad_k *= zoh.ad;
        // An upper bound on lambda_max of the PSD Gramian (the trace, or Gershgorin's
        // largest absolute row sum), so the energy bound stays a lower bound.
        let rows = (0..NX)
            .map(|i| gram.row(i).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let lambda = gram.trace().min(rows);
        table.push(ToGo {
            ad_k,
            energy_per_d2: if lambda > 0.0 {
                0.5 * problem.dt / lambda
            } else {
                f64::INFINITY
            },
            reach,
        });
    }
    table
}

/// [`Core::cost_to_go`] from a `to_go` table (0 beyond its end).
fn bound_in<const NX: usize>(
    table: &[ToGo<NX>],
    goal: &SVector<f64, NX>,
    tol: f64,
    x: &SVector<f64, NX>,
    k: u32,
) -> f64 {
    let Some(t) = table.get(k as usize) else {
        return 0.0;
    };
    let e = goal - t.ad_k * x;
    // Distance from the needed displacement e to the box of reachable ones.
    let outside = e.zip_map(&t.reach, |ei, ri| (ei.abs() - ri * (1.0 + 1e-9)).max(0.0));
    if outside.norm() > tol + 1e-12 {
        return f64::INFINITY;
    }
    let d = (e.norm() - tol).max(0.0);
    if d == 0.0 {
        return 0.0;
    }
    t.energy_per_d2 * d * d * (1.0 - 1e-9)
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Core<NX, NU, S> {
    /// Validate `config` against `problem`; build the propagator and the sampler.
    pub(crate) fn new(
        problem: &Problem<NX, NU, S>,
        config: &PlannerConfig,
    ) -> Result<Self, PlanError> {
        config.validate()?;
        let horizon = config.horizon_steps(problem.dt)?;
        let propagator = problem.propagator()?;
        let sampler = if config.schedule.min_p() < 1.0 {
            MixedControlSampler::new(problem.control_box)?
        } else {
            MixedControlSampler::new(problem.control_box)
                .unwrap_or_else(|_| MixedControlSampler::continuous_only(problem.control_box))
        };
        let to_go = horizon.map_or_else(Vec::new, |n| to_go_table(problem, n));
        let steer = match config.goal_connection {
            0 => None,
            m => Some(
                GoalSteer::new(problem, m).ok_or_else(|| PlanError::InvalidConfig {
                    field: "goal_connection",
                    reason: format!(
                        "needs a linear system with a control-energy cost; `{}` is not linear",
                        problem.system.name()
                    ),
                })?,
            ),
        };
        if config.heuristic == RankingHeuristic::IncumbentHorizon
            && to_go_table(problem, 1).is_empty()
        {
            return Err(PlanError::InvalidConfig {
                field: "heuristic",
                reason: format!(
                    "\"incumbent-horizon\" needs a linear system with a control-energy cost; `{}` \
                     is not linear",
                    problem.system.name()
                ),
            });
        }
        let core = Self {
            problem: problem.clone(),
            propagator,
            sampler,
            config: *config,
            horizon,
            to_go,
            steer,
        };
        if core.uses_search() && !(1..=MAX_STATE_DIM).contains(&NX) {
            return Err(PlanError::UnsupportedDimension {
                algorithm: config.algorithm.name(),
                nx: NX,
                dims: NX + core.extra_dims(),
            });
        }
        Ok(core)
    }

    /// Whether this configuration runs [`Core::run`] (anything but the paper at its defaults).
    pub(crate) fn uses_search(&self) -> bool {
        let c = &self.config;
        c.algorithm != PlannerAlgorithm::Paper
            || c.goal_bias > 0.0
            || c.controls_per_extension != 1
            || self.horizon.is_some()
            || c.goal_connection > 0
    }

    /// An admissible lower bound on the cost from `x` to the goal ball in exactly `k` more
    /// steps (+inf if no admissible control reaches it), for a fixed horizon and a linear
    /// system: the unconstrained minimum energy to move A_d^k x into the ball is at least
    /// dt/2 d^2 / lambda (lambda an upper bound of the Gramian's largest eigenvalue), d the
    /// distance of A_d^k x to the ball; and k controls within the bounds move each state
    /// coordinate at most sum_j |A_d^j B_d| |u|_max, so a ball farther than goal_tol from
    /// that box of displacements is out of reach. 0 where no table applies. Both
    /// bounds are shrunk by 1e-9 relative so integrator rounding never prunes a real path.
    pub(crate) fn cost_to_go(&self, x: &SVector<f64, NX>, k: u32) -> f64 {
        bound_in(&self.to_go, &self.problem.goal, self.problem.goal_tol, x, k)
    }

    /// Weight of the cost coordinate, if the metric has one.
    fn cost_weight(&self) -> Option<f64> {
        match self.config.algorithm {
            PlannerAlgorithm::Paper => None,
            PlannerAlgorithm::AoRrt => Some(self.config.ao_rrt.cost_weight),
            PlannerAlgorithm::Sst => self.config.sst.cost_weight,
        }
    }

    /// Coordinates beyond x: time (fixed horizon), cost.
    pub(crate) fn extra_dims(&self) -> usize {
        usize::from(self.horizon.is_some()) + usize::from(self.cost_weight().is_some())
    }

    /// Plan from `x0` with the search loop, in the metric space of the right dimension.
    pub(crate) fn run<O: Observer<NX, NU>>(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        let d = NX + self.extra_dims();
        match d {
            1 => self.run_in::<1, O>(x0, seed, observer),
            2 => self.run_in::<2, O>(x0, seed, observer),
            3 => self.run_in::<3, O>(x0, seed, observer),
            4 => self.run_in::<4, O>(x0, seed, observer),
            5 => self.run_in::<5, O>(x0, seed, observer),
            6 => self.run_in::<6, O>(x0, seed, observer),
            7 => self.run_in::<7, O>(x0, seed, observer),
            8 => self.run_in::<8, O>(x0, seed, observer),
            _ => unreachable!("dimension checked in Core::new"),
        }
    }

    #[allow(clippy::too_many_lines)]
    fn run_in<const D: usize, O: Observer<NX, NU>>(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        debug_assert_eq!(D, NX + self.extra_dims());
        let cfg = &self.config;
        let problem = &self.problem;
        let algorithm = cfg.algorithm;
        let is_sst = algorithm == PlannerAlgorithm::Sst;
        let is_ao = algorithm == PlannerAlgorithm::AoRrt;
        let bound = algorithm != PlannerAlgorithm::Paper;
        let dt = problem.dt;
        let n_fixed = self.horizon.unwrap_or(u32::MAX);
        let wt = self.horizon.map(|_| cfg.time_weight * dt);
        let wc = self.cost_weight();
        // (x, w_t t, w_c cost) with t = depth dt (`depth` in steps, possibly fractional for
        // samples); `with_cost = false` zeroes the cost coordinate.
        let point = |x: &SVector<f64, NX>, depth: f64, cost: f64, with_cost: bool| -> [f64; D] {
            let mut p = [0.0; D];
            for i in 0..NX {
                p[i] = x[i] + 0.0;
            }
            let mut k = NX;
            if let Some(w) = wt {
                p[k] = w * depth;
                k += 1;
            }
            if let Some(w) = wc
                && with_cost
            {
                p[k] = w * cost;
            }
            p
        };
        // The incumbent-horizon heuristic (free horizon): the bound table up to the best
        // path's N (grown at improvements), that N and that cost.
        let incumbent_rank = cfg.heuristic == RankingHeuristic::IncumbentHorizon;
        let rank_table: RefCell<Vec<ToGo<NX>>> = RefCell::new(Vec::new());
        let n_best = Cell::new(u32::MAX);
        let c_best = Cell::new(f64::INFINITY);
        // What a node promises: cost so far plus the fixed horizon's cost-to-go bound, or
        // with the incumbent-horizon heuristic the bound at the best path's N (a node that
        // cannot reach the ball by then ranks as the best cost; one at depth >= N as its
        // cost so far).
        let rank = |x: &SVector<f64, NX>, depth: u32, cost: f64| -> f64 {
            if !incumbent_rank {
                return cost + self.cost_to_go(x, n_fixed.saturating_sub(depth));
            }
            if depth >= n_best.get() {
                return cost;
            }
            let h = bound_in(
                &rank_table.borrow(),
                &problem.goal,
                problem.goal_tol,
                x,
                n_best.get() - depth,
            );
            if h.is_finite() {
                cost + h
            } else {
                cost.max(c_best.get())
            }
        };
        let ranked = !self.to_go.is_empty() || incumbent_rank;
        // AO-RRT with a ranking: the cost coordinate of a node is w_c times what it promises,
        // so cost samples in [0, c_best] pick nodes by that rather than by what they spent
        // (as in A*).
        let f_metric = is_ao && ranked;
        let node_point = |x: &SVector<f64, NX>, depth: f64, cost: f64, with_cost: bool| {
            let f = if f_metric {
                rank(x, depth as u32, cost)
            } else {
                cost
            };
            point(x, depth, f, with_cost)
        };
        // SST's best-near selection ranks nodes the same way.
        let sst_f = is_sst && ranked;
        let k_controls = cfg.controls_per_extension;
        let max_steps = if is_sst { cfg.sst.max_steps } else { 1 };
        let r2_select = cfg.sst.selection_radius * cfg.sst.selection_radius;
        let r2_prune = cfg.sst.pruning_radius * cfg.sst.pruning_radius;
        // Without c_max, AO-RRT searches on (x, t) alone until the first solution.
        let paper_like = is_ao && cfg.ao_rrt.c_max.is_none();

        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let capacity = cfg.node_capacity();
        let mut tree = Tree::with_root(*x0, capacity);
        let mut status: Vec<u8> = Vec::with_capacity(capacity);
        status.push(ACTIVE);
        let mut children: Vec<u32> = Vec::with_capacity(if is_sst { capacity } else { 0 });
        if is_sst {
            children.push(0);
        }
        let mut index = KdIndex::<D>::with_capacity(capacity);
        index.insert(0, &node_point(x0, 0.0, 0.0, true));
        let mut pre = KdIndex::<D>::with_capacity(if paper_like { capacity } else { 0 });
        if paper_like {
            pre.insert(0, &point(x0, 0.0, 0.0, false));
        }
        let mut witnesses = KdIndex::<D>::with_capacity(if is_sst { capacity / 4 } else { 0 });
        let mut reps: Vec<u32> = Vec::with_capacity(if is_sst { capacity / 4 } else { 0 });
        if is_sst {
            witnesses.insert(0, &point(x0, 0.0, 0.0, true));
            reps.push(0);
        }
        let steps_cap = max_steps as usize;
        let mut cand: Vec<(SVector<f64, NX>, f64)> = Vec::with_capacity(steps_cap);
        let mut chain: Vec<(SVector<f64, NX>, f64)> = Vec::with_capacity(steps_cap);
        let mut link: Vec<(SVector<f64, NX>, f64, SVector<f64, NU>)> =
            Vec::with_capacity(cfg.goal_connection as usize);

        let mut best_cost = f64::INFINITY;
        let mut pinned = NONE;
        let mut incumbent = Incumbent::new();
        let mut rejected_out_of_bounds = 0;
        let mut rejected_integration = 0;
        let mut pruned = 0;
        let mut iterations = 0;
        let mut stop_reason = StopReason::MaxIterations;

        // Take node `i` out of the active set (if it is in it).
        macro_rules! deactivate {
            ($i:expr) => {{
                let i: usize = $i;
                if status[i] == ACTIVE {
                    let n = tree.node(i);
                    index.remove(
                        i as u32,
                        &node_point(&n.x, f64::from(n.depth), n.cost, true),
                    );
                    status[i] = INACTIVE;
                }
            }};
        }
        // Append the steps (x, s, u) below node `from` as internal nodes, telling the
        // observer; the last node's index.
        macro_rules! add_chain {
            ($from:expr, $iteration:expr, $steps:expr) => {{
                let mut prev: usize = $from;
                for (x, s, u) in $steps {
                    let i = tree.add_child(prev, x, s, u);
                    status.push(INTERNAL);
                    if is_sst {
                        children.push(0);
                        children[prev] += 1;
                    }
                    observer.observe(&PlannerEvent::NodeAdded {
                        iteration: $iteration,
                        index: i,
                        node: tree.node(i),
                        parent: tree.node(prev),
                    });
                    prev = i;
                }
                prev
            }};
        }
        // SST: remove `i` and its ancestors while they are inactive leaves.
        macro_rules! remove_dead_leaves {
            ($i:expr) => {{
                let mut i: usize = $i;
                while i != 0
                    && i as u32 != pinned
                    && (status[i] == INACTIVE || status[i] == INTERNAL)
                    && children[i] == 0
                {
                    status[i] = DEAD;
                    pruned += 1;
                    let p = tree.node(i).parent().expect("not the root");
                    children[p] -= 1;
                    i = p;
                }
            }};
        }

        if cfg.max_nodes.is_some_and(|m| tree.len() >= m) {
            stop_reason = StopReason::MaxNodes;
        } else {
            for iteration in 1..=cfg.max_iter {
                iterations = iteration;
                // 1. Sample.
                let to_goal = cfg.goal_bias > 0.0 && rng.random::<f64>() < cfg.goal_bias;
                let x_s = if to_goal {
                    problem.goal
                } else {
                    problem.state_box.sample(&mut rng)
                };
                let t_s = match self.horizon {
                    None => 0.0,
                    Some(_) if to_goal => f64::from(n_fixed),
                    Some(_) => rng.random::<f64>() * f64::from(n_fixed),
                };
                let pre_phase = paper_like && incumbent.best.is_none();
                let c_s = if is_ao && !pre_phase {
                    let top = if incumbent.best.is_some() {
                        best_cost
                    } else {
                        cfg.ao_rrt.c_max.unwrap_or(0.0)
                    };
                    rng.random::<f64>() * top
                } else {
                    0.0
                };
                let q = point(&x_s, t_s, c_s, !pre_phase);
                // 2. Select.
                let selected = if is_sst {
                    let mut sel: Option<(u32, f64)> = None;
                    index.within(&q, r2_select, |i, _| {
                        let n = tree.node(i as usize);
                        let c = if sst_f {
                            rank(&n.x, n.depth, n.cost)
                        } else {
                            n.cost
                        };
                        if sel.is_none_or(|(j, cj)| c < cj || (c == cj && i < j)) {
                            sel = Some((i, c));
                        }
                    });
                    sel.map(|s| s.0).or_else(|| index.nearest(&q).map(|n| n.0))
                } else if pre_phase {
                    pre.nearest(&q).map(|n| n.0)
                } else {
                    index.nearest(&q).map(|n| n.0)
                };
                let Some(near) = selected else {
                    // Nothing left to extend (cannot happen while the root is indexed).
                    break;
                };
                let near = near as usize;
                let parent = *tree.node(near);
                // 3. Extend with the best of k controls.
                let p = cfg.schedule.p(tree.len());
                let mut kept: Option<(f64, SVector<f64, NU>)> = None;
                let mut failed_integration = false;
                for _ in 0..k_controls {
                    let (u, _) = self.sampler.sample(p, &mut rng);
                    let steps = if max_steps > 1 {
                        rng.random_range(1..=max_steps)
                    } else {
                        1
                    };
                    let steps = steps.min(n_fixed.saturating_sub(parent.depth));
                    cand.clear();
                    let (mut x, mut s) = (parent.x, parent.cost);
                    let mut ok = true;
                    for j in 0..steps {
                        match self.propagator.step(&x, s, &u) {
                            Ok((xn, sn)) if problem.state_box.contains(&xn) => {
                                (x, s) = (xn, sn);
                                cand.push((x, s));
                            }
                            Ok(_) => {
                                ok = false;
                                failed_integration = false;
                                break;
                            }
                            Err(_) => {
                                ok = false;
                                failed_integration = true;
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
                        let depth = f64::from(parent.depth) + cand.len() as f64;
                        dist2(&node_point(&x, depth, s, !pre_phase), &q)
                    };
                    if kept.is_none_or(|(dk, _)| d < dk) {
                        kept = Some((d, u));
                        std::mem::swap(&mut cand, &mut chain);
                    }
                }
                let Some((_, u)) = kept else {
                    if failed_integration {
                        rejected_integration += 1;
                    } else {
                        rejected_out_of_bounds += 1;
                    }
                    continue;
                };
                let (x_new, s_new) = *chain.last().expect("at least one step");
                let depth_new = parent.depth + chain.len() as u32;
                let at_end = depth_new >= n_fixed;
                let goal =
                    problem.goal_reached(&x_new) && self.horizon.is_none_or(|n| depth_new == n);
                let improves = goal && s_new < best_cost;
                // 4. Prune.
                if at_end && !goal {
                    pruned += 1;
                    continue;
                }
                let h = self.cost_to_go(&x_new, n_fixed.saturating_sub(depth_new));
                if h == f64::INFINITY || (bound && s_new + h >= best_cost) {
                    pruned += 1;
                    continue;
                }
                let p_new = node_point(&x_new, f64::from(depth_new), s_new, true);
                if !at_end && index.contains(&p_new) {
                    // An exact duplicate (a sibling under the same integer control, a child
                    // at an equilibrium): it adds nothing.
                    pruned += 1;
                    continue;
                }
                let mut witness = NONE;
                if is_sst {
                    witness = match witnesses.nearest(&p_new) {
                        Some((w, d2)) if d2 <= r2_prune => w,
                        _ => {
                            let w = reps.len() as u32;
                            witnesses.insert(w, &p_new);
                            reps.push(NONE);
                            w
                        }
                    };
                    let rep = reps[witness as usize];
                    if rep != NONE && tree.node(rep as usize).cost <= s_new && !improves {
                        pruned += 1;
                        continue;
                    }
                }
                // 5. Add.
                let new = add_chain!(near, iteration, chain.iter().map(|&(x, s)| (x, s, u)));
                if !at_end {
                    status[new] = ACTIVE;
                    index.insert(new as u32, &p_new);
                    if pre_phase {
                        pre.insert(new as u32, &point(&x_new, f64::from(depth_new), 0.0, false));
                    }
                }
                if is_sst {
                    let rep = reps[witness as usize];
                    if rep != NONE {
                        deactivate!(rep as usize);
                        remove_dead_leaves!(rep as usize);
                    }
                    reps[witness as usize] = new as u32;
                }
                // The node of a cheaper path into the goal, and how many of its last steps
                // are a goal connection.
                let mut goal_node = improves.then_some((new, 0));
                // 6. Goal connection (linear systems): the least-energy steps into the ball.
                if let Some(st) = &self.steer
                    && !at_end
                    && !goal
                {
                    let (m_lo, m_hi) = match self.horizon {
                        Some(n) => (n - depth_new, (n - depth_new).min(st.max_steps())),
                        None => (1, st.max_steps()),
                    };
                    let mut pick: Option<Connection<NX>> = None;
                    for m in m_lo..=m_hi {
                        let budget = pick.map_or(best_cost - s_new, |b| b.energy);
                        if let Some(c) = st.connect(&x_new, m, budget) {
                            pick = Some(c);
                        }
                    }
                    if let Some(c) = pick {
                        link.clear();
                        let (mut x, mut s) = (x_new, s_new);
                        for j in 0..c.steps {
                            let u = st.control(&c, j);
                            match self.propagator.step(&x, s, &u) {
                                Ok((xn, sn)) if problem.state_box.contains(&xn) => {
                                    (x, s) = (xn, sn);
                                    link.push((x, s, u));
                                }
                                _ => break,
                            }
                        }
                        if link.len() == c.steps as usize
                            && problem.goal_reached(&x)
                            && s < best_cost
                        {
                            let end = add_chain!(new, iteration, link.iter().copied());
                            goal_node = Some((end, link.len()));
                        }
                    }
                }
                if let Some((new, connected_steps)) = goal_node {
                    best_cost = tree.node(new).cost;
                    pinned = new as u32;
                    if incumbent_rank {
                        // The ranking now aims at the new best path's horizon (the table
                        // grows here, with the new best path's allocations).
                        let n = tree.node(new).depth;
                        n_best.set(n);
                        c_best.set(best_cost);
                        let len = rank_table.borrow().len();
                        if len <= n as usize {
                            let upto = n.max(2 * len as u32);
                            *rank_table.borrow_mut() = to_go_table(problem, upto);
                        }
                    }
                    incumbent.improve(&tree, new, connected_steps, iteration, observer);
                    if incumbent_rank && f_metric {
                        // Every indexed point moves with the ranking: re-index.
                        index.clear();
                        for (i, _) in status.iter().enumerate().filter(|(_, s)| **s == ACTIVE) {
                            let n = tree.node(i);
                            index.insert(
                                i as u32,
                                &node_point(&n.x, f64::from(n.depth), n.cost, true),
                            );
                        }
                    }
                    if cfg.stop_at_first {
                        stop_reason = StopReason::FirstSolution;
                        break;
                    }
                    if paper_like && pre_phase {
                        pre.clear();
                    }
                    if bound {
                        // Branch and bound: what cannot beat the new best leaves the index.
                        for i in 0..tree.len() {
                            let n = tree.node(i);
                            if status[i] == ACTIVE
                                && n.cost + self.cost_to_go(&n.x, n_fixed.saturating_sub(n.depth))
                                    >= best_cost
                            {
                                deactivate!(i);
                                pruned += 1;
                                if is_sst {
                                    remove_dead_leaves!(i);
                                }
                            }
                        }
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
        let mut best = incumbent.best;
        if is_sst && status.contains(&DEAD) {
            (tree, best) = compact(&tree, &status, best);
        }
        PlanResult {
            tree,
            best,
            first: incumbent.first,
            history: incumbent.history,
            iterations,
            rejected_out_of_bounds,
            rejected_integration,
            pruned,
            stop_reason,
        }
    }
}

/// The tree without its dead nodes (their descendants are dead too), and the best path's
/// end node renumbered.
fn compact<const NX: usize, const NU: usize>(
    tree: &Tree<NX, NU>,
    status: &[u8],
    best: Option<Solution<NX, NU>>,
) -> (Tree<NX, NU>, Option<Solution<NX, NU>>) {
    let live = status.iter().filter(|&&s| s != DEAD).count();
    let mut out = Tree::with_root(tree.root().x, live);
    let mut map = vec![NONE; tree.len()];
    map[0] = 0;
    for (i, n) in tree.nodes().iter().enumerate().skip(1) {
        if status[i] == DEAD {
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
    (out, best)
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
    /// goal is reachable from each of its nodes.
    #[test]
    fn cost_to_go_is_admissible_along_real_paths() {
        let p = problem();
        let config = PlannerConfig {
            goal_bias: 0.1,
            fixed_horizon: Some(1.8),
            time_weight: 5.0,
            ..PlannerConfig::paper(20_000)
        };
        let core = Core::new(&p, &config).unwrap();
        assert_eq!(core.to_go.len(), 19);
        let mut checked = 0;
        let mut tight = 0.0_f64;
        for seed in 0..10 {
            let r = core.run(&p.x0, seed, &mut crate::NoObserver);
            let Some(best) = &r.best else { continue };
            assert_eq!(best.steps, 18);
            for (i, (x, s)) in best.states.iter().zip(&best.costs).enumerate() {
                let h = core.cost_to_go(x, 18 - i as u32);
                assert!(h.is_finite(), "seed {seed}: node {i} deemed unreachable");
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
