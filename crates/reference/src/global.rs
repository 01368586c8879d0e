//! The certified global optimum of the discretised problem among obstacles (linear systems).
//!
//! The problem is [`crate::solve_qp`]'s at horizon N (same cost with the time weight, control
//! box, state box at the knots, terminal) with the obstacles imposed at every checked instant
//! t_k + j dt / m, j = 1..m, of every step (the instants of [`ocp::CollisionChecker`], exact
//! zero-order-hold states x(τ_j) = e^{A τ_j} x_k + Γ(τ_j) u_k in between): each checked state
//! must lie outside at least one face of each obstacle (outside the disc itself for a disc).
//! That disjunction makes it non-convex; [`global_optimum`] solves it by best-first branch
//! and bound on Clarabel (with dives: depth first along the least-bound child until an
//! incumbent exists, and at doubling node counts after), keeping the incumbent (a feasible
//! path: an upper bound) and a
//! certified lower bound apart.
//!
//! - A node fixes, for some (instant, obstacle) pairs, a region the checked state must lie
//!   in (a face of a box or polygon; for a disc an angular sector about its centre together
//!   with the sector's chord, which every point of the sector outside the disc satisfies) and
//!   drops the other pairs: a convex relaxation of its part of the search. The pair of
//!   deepest penetration of the node's optimum is branched on: one child per face, per sector
//!   of the inscribed `disc_sides`-gon for a disc, or the two halves of a disc's fixed sector.
//! - A node's bound is the dual function at Clarabel's multipliers made exactly dual feasible
//!   (projection onto the cones, the dynamics multipliers recomputed by the costate
//!   recursion, the minimum over the controls in closed form since the cost is positive
//!   definite in them): a lower bound on the node's relaxation by weak duality whatever
//!   Clarabel's accuracy (up to rounding; it agrees with Clarabel's `obj_val_dual` to 1e-7
//!   relative), and never below its parent's. Nodes are dropped only on a full-accuracy
//!   infeasibility certificate of Clarabel.
//! - The global lower bound is the least bound over the open nodes, the nodes closed without
//!   children (pruned: bound >= incumbent (1 - rel_gap); or resolved: collision-free) and
//!   those whose QP failed (at their parent's bound), and the incumbent's cost.
//! - Incumbents clear the true shapes (discs included) at every checked instant, their
//!   controls re-simulated by the exact zero-order hold: a node's optimum when strictly
//!   collision-free, else restrictions ([`restricted_optimum`]: the held faces, or tangents of
//!   a disc, imposed with [`FACE_MARGIN`]) of the node optimum's class (the fixed regions,
//!   and the face each other checked state is most outside of). Restrictions are tried at
//!   resolved nodes, at the root, at depths that are powers of two and at every node until an
//!   incumbent exists; with discs the tangents are moved to the restricted path's own angles
//!   and re-solved while the cost drops.

mod bnb;
pub mod faces;
pub mod local;
mod program;
pub mod restriction;

use std::ops::RangeInclusive;
use std::time::Instant;

use nalgebra::SVector;
use ocp::{Problem, System};
use serde::{Deserialize, Serialize};

pub use faces::{FaceAssignment, HeldFace, face_assignment};
pub use local::{LOCAL_TRAP_ROUNDS, LocalTrap, local_from_relaxation};
pub use restriction::{FACE_MARGIN, restricted_optimum};

use crate::error::ReferenceError;
use crate::terminal::Terminal;
use program::ObstacleQp;

/// Limits and tolerances of the branch and bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GlobalSettings {
    /// Most node relaxations solved (checked before each expansion, so a search may exceed
    /// it by one node's children).
    pub node_limit: usize,
    /// Most wall-clock seconds (checked before each expansion).
    pub time_limit: f64,
    /// Relative gap (cost - lower bound) / cost at which the incumbent is optimal; also the
    /// pruning rule (bound >= cost (1 - rel_gap)).
    pub rel_gap: f64,
    /// Sides of the regular polygon inscribed in a disc whose sectors a disc is first
    /// branched into (>= 3); the sectors are halved as the search goes deeper.
    pub disc_sides: usize,
}

impl Default for GlobalSettings {
    /// 100 000 nodes, 60 s, a relative gap of 1e-6, octagons for discs.
    fn default() -> Self {
        Self {
            node_limit: 100_000,
            time_limit: 60.0,
            rel_gap: 1e-6,
            disc_sides: 8,
        }
    }
}

/// How a global search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GlobalStatus {
    /// (cost - lower_bound) / cost <= rel_gap: the incumbent is the global optimum.
    Optimal,
    /// The node or time limit stopped the search (or a node's QP failed numerically) before
    /// the gap closed; both numbers are valid.
    GapOpen,
    /// Proven: every node of the search is infeasible by a full-accuracy certificate of
    /// Clarabel (no collision-free path of N steps).
    Infeasible,
}

impl GlobalStatus {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Optimal => "optimal",
            Self::GapOpen => "gap_open",
            Self::Infeasible => "infeasible",
        }
    }
}

/// The result of [`global_optimum`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalSolution<const NX: usize, const NU: usize> {
    /// Outcome.
    pub status: GlobalStatus,
    /// Steps N.
    pub n_steps: usize,
    /// Terminal condition.
    pub terminal: Terminal,
    /// Certified lower bound on the optimum (+inf when infeasible), time cost included.
    pub lower_bound: f64,
    /// The incumbent's cost J = Σ dt/2 u_k^T diag(r) u_k + rho N dt (an upper bound).
    pub cost: Option<f64>,
    /// The time part rho N dt.
    pub time_cost: f64,
    /// The incumbent's x_0..x_N (exact zero-order-hold re-simulation of its controls; empty
    /// without an incumbent).
    pub states: Vec<SVector<f64, NX>>,
    /// The incumbent's u_0..u_{N-1}.
    pub controls: Vec<SVector<f64, NU>>,
    /// The incumbent's class (empty without an incumbent).
    pub faces: FaceAssignment,
    /// Node relaxations solved.
    pub nodes: usize,
    /// Restrictions solved (incumbent candidates).
    pub restrictions: usize,
    /// Nodes left open when a limit stopped the search.
    pub open_nodes: usize,
    /// Nodes whose QP failed numerically (kept in the lower bound at their parent's bound).
    pub unresolved_nodes: usize,
    /// Wall-clock seconds.
    pub solve_time: f64,
}

impl<const NX: usize, const NU: usize> GlobalSolution<NX, NU> {
    /// (cost - lower_bound) / cost, when there is an incumbent.
    pub fn gap(&self) -> Option<f64> {
        self.cost
            .map(|c| (c - self.lower_bound) / c.abs().max(f64::MIN_POSITIVE))
    }
}

/// The global optimum at `n_steps` among the problem's obstacles, by branch and bound (see
/// [`crate::global`]). `incumbent_controls` (e.g. a planner's path, N controls from
/// x_0) seeds the incumbent: its own cost when its exact re-simulation meets every constraint
/// (the planner's goal test, the boxes, the obstacles at the checked instants), and the
/// restriction of its class ([`face_assignment`]) in any case. Without obstacles it is the
/// QP of [`crate::solve_qp`] (one node).
pub fn global_optimum<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    incumbent_controls: Option<&[SVector<f64, NU>]>,
    settings: &GlobalSettings,
) -> Result<GlobalSolution<NX, NU>, ReferenceError> {
    check_settings(settings)?;
    let qp = ObstacleQp::new(problem, n_steps, terminal)?;
    solve_assembled(&qp, incumbent_controls, settings, f64::INFINITY)
}

fn check_settings(settings: &GlobalSettings) -> Result<(), ReferenceError> {
    if settings.disc_sides < 3 {
        return Err(ReferenceError::BadProblem("disc_sides must be at least 3"));
    }
    if !(settings.rel_gap.is_finite() && settings.rel_gap >= 0.0) {
        return Err(ReferenceError::BadProblem(
            "rel_gap must be finite and >= 0",
        ));
    }
    if settings.time_limit.is_nan() {
        return Err(ReferenceError::BadProblem("time_limit must be a number"));
    }
    Ok(())
}

fn solve_assembled<const NX: usize, const NU: usize>(
    qp: &ObstacleQp<NX, NU>,
    incumbent_controls: Option<&[SVector<f64, NU>]>,
    settings: &GlobalSettings,
    cutoff: f64,
) -> Result<GlobalSolution<NX, NU>, ReferenceError> {
    let mut search = bnb::Search::new(qp, settings, cutoff);
    if let Some(controls) = incumbent_controls {
        if controls.len() != qp.n {
            return Err(ReferenceError::BadProblem(
                "the incumbent must have one control per step",
            ));
        }
        if !controls.iter().all(|u| u.iter().all(|v| v.is_finite())) {
            return Err(ReferenceError::BadProblem(
                "the incumbent's controls must be finite",
            ));
        }
        search.offer_path(controls)?;
    }
    search.run()
}

/// One horizon of [`global_best_horizon`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HorizonBracket {
    /// Steps N.
    pub n_steps: usize,
    /// Outcome of the search at N.
    pub status: GlobalStatus,
    /// Certified lower bound at N.
    pub lower_bound: f64,
    /// Incumbent at N.
    pub cost: Option<f64>,
    /// Whether the search at N stopped because its lower bound reached the best cost of
    /// another horizon (this N cannot hold the minimum; its cost may then be missing).
    pub dominated: bool,
    /// Node relaxations solved at N.
    pub nodes: usize,
    /// Wall-clock seconds at N.
    pub solve_time: f64,
}

/// The result of [`global_best_horizon`]: min over N of J*(N) lies in
/// [`lower_bound`, `cost`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalBestHorizon<const NX: usize, const NU: usize> {
    /// Optimal when the bracket is closed to the relative gap, Infeasible when every N is,
    /// GapOpen otherwise.
    pub status: GlobalStatus,
    /// min over N of the certified lower bounds.
    pub lower_bound: f64,
    /// min over N of the incumbents' costs.
    pub cost: Option<f64>,
    /// The N of `cost`.
    pub best_steps: Option<usize>,
    /// The search at that N.
    pub best: Option<GlobalSolution<NX, NU>>,
    /// Every N of the range, in increasing N.
    pub horizons: Vec<HorizonBracket>,
    /// Node relaxations solved over all N (those of the searches given to
    /// [`global_best_horizon_given`] included).
    pub nodes: usize,
    /// Wall-clock seconds.
    pub solve_time: f64,
}

/// Brackets min over N in `n_range` of the global optimum J*(N): [min over N of the certified
/// lower bounds, min over N of the incumbents]. The horizons are searched in increasing order
/// of their obstacle-free bound (the root relaxation), each with `settings`' limits, and a
/// search at N stops at the best cost found at another N (nodes whose bound reaches it
/// cannot lower the minimum: their bound still enters the bracket). Horizons whose root bound
/// already reaches it are not searched further (`dominated`).
pub fn global_best_horizon<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_range: RangeInclusive<usize>,
    terminal: Terminal,
    settings: &GlobalSettings,
) -> Result<GlobalBestHorizon<NX, NU>, ReferenceError> {
    global_best_horizon_given(problem, n_range, terminal, settings, &[])
}

/// [`global_best_horizon`] with the searches of some horizons already done: each of `known`
/// (a [`global_optimum`] of this problem, `terminal` and `settings` at an N of the range) whose
/// search finished (`optimal` or `infeasible`) enters the bracket as it is instead of being
/// searched again, and the least of their costs is the first cutoff of the other horizons'
/// searches. The bracket is as certified as [`global_best_horizon`]'s (every lower bound is a
/// search's own); the searches skipped are the saving (a comparison has already solved the N
/// of its planners' paths). A `gap_open` search is searched again, with the cutoff.
pub fn global_best_horizon_given<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_range: RangeInclusive<usize>,
    terminal: Terminal,
    settings: &GlobalSettings,
    known: &[GlobalSolution<NX, NU>],
) -> Result<GlobalBestHorizon<NX, NU>, ReferenceError> {
    let started = Instant::now();
    check_settings(settings)?;
    let (lo, hi) = (*n_range.start(), *n_range.end());
    if lo == 0 {
        return Err(ReferenceError::ZeroSteps);
    }
    crate::check_steps(hi as f64)?;
    if known.iter().any(|k| k.terminal != terminal) {
        return Err(ReferenceError::BadProblem(
            "a known search must have the best horizon's terminal",
        ));
    }
    // The finished searches given, one per N (the first of an N), enter as they are.
    let mut given: Vec<&GlobalSolution<NX, NU>> = Vec::new();
    for k in known {
        let finished = matches!(k.status, GlobalStatus::Optimal | GlobalStatus::Infeasible);
        if finished && n_range.contains(&k.n_steps) && !given.iter().any(|g| g.n_steps == k.n_steps)
        {
            given.push(k);
        }
    }
    let mut best: Option<GlobalSolution<NX, NU>> = None;
    let mut horizons = Vec::new();
    let mut nodes = 0;
    for &k in &given {
        nodes += k.nodes;
        horizons.push(HorizonBracket {
            n_steps: k.n_steps,
            status: k.status,
            lower_bound: k.lower_bound,
            cost: k.cost,
            dominated: false,
            nodes: k.nodes,
            solve_time: k.solve_time,
        });
        let cutoff = best.as_ref().and_then(|b| b.cost).unwrap_or(f64::INFINITY);
        if k.cost.is_some_and(|c| c < cutoff) {
            best = Some(k.clone());
        }
    }
    // Root bounds: one relaxation per N (no face row) not given.
    let mut order = Vec::new();
    let mut assembled = Vec::new();
    for n in lo..=hi {
        if given.iter().any(|g| g.n_steps == n) {
            assembled.push(None);
            continue;
        }
        let qp = ObstacleQp::new(problem, n, terminal)?;
        let root = qp.solve(&[])?;
        let bound = if crate::qp::map_status(root.status).is_solved() {
            root.bound
        } else {
            f64::NEG_INFINITY
        };
        let infeasible = crate::qp::map_status(root.status).is_infeasible();
        order.push((bound, n, infeasible));
        assembled.push(Some(qp));
    }
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for &(root_bound, n, infeasible) in &order {
        let qp = assembled[n - lo].take().expect("each N once");
        let cutoff = best.as_ref().and_then(|b| b.cost).unwrap_or(f64::INFINITY);
        if infeasible {
            horizons.push(HorizonBracket {
                n_steps: n,
                status: GlobalStatus::Infeasible,
                lower_bound: f64::INFINITY,
                cost: None,
                dominated: false,
                nodes: 1,
                solve_time: 0.0,
            });
            nodes += 1;
            continue;
        }
        if root_bound >= cutoff - settings.rel_gap * cutoff.abs() {
            horizons.push(HorizonBracket {
                n_steps: n,
                status: GlobalStatus::GapOpen,
                lower_bound: root_bound,
                cost: None,
                dominated: true,
                nodes: 1,
                solve_time: 0.0,
            });
            nodes += 1;
            continue;
        }
        let sol = solve_assembled(&qp, None, settings, cutoff)?;
        nodes += sol.nodes;
        let better = sol.cost.is_some_and(|c| c < cutoff);
        horizons.push(HorizonBracket {
            n_steps: n,
            status: sol.status,
            lower_bound: sol.lower_bound,
            cost: sol.cost,
            dominated: !better && sol.lower_bound >= cutoff - settings.rel_gap * cutoff.abs(),
            nodes: sol.nodes,
            solve_time: sol.solve_time,
        });
        if better {
            best = Some(sol);
        }
    }
    // A given horizon that does not hold the minimum is dominated when its bound reaches it.
    if let Some((best_n, c)) = best.as_ref().and_then(|b| b.cost.map(|c| (b.n_steps, c))) {
        for h in horizons.iter_mut().take(given.len()) {
            h.dominated = h.n_steps != best_n && h.lower_bound >= c - settings.rel_gap * c.abs();
        }
    }
    horizons.sort_by_key(|h| h.n_steps);
    let lower_bound = horizons
        .iter()
        .map(|h| h.lower_bound)
        .fold(f64::INFINITY, f64::min);
    let cost = best.as_ref().and_then(|b| b.cost);
    let status = match cost {
        Some(c) if c - lower_bound <= settings.rel_gap * c.abs() => GlobalStatus::Optimal,
        None if horizons
            .iter()
            .all(|h| h.status == GlobalStatus::Infeasible) =>
        {
            GlobalStatus::Infeasible
        }
        _ => GlobalStatus::GapOpen,
    };
    Ok(GlobalBestHorizon {
        status,
        lower_bound,
        cost,
        best_steps: best.as_ref().map(|b| b.n_steps),
        best,
        horizons,
        nodes,
        solve_time: started.elapsed().as_secs_f64(),
    })
}
