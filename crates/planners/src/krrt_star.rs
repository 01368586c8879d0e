//! Kinodynamic RRT* with exact steering for linear systems (Webb & van den Berg, ICRA 2013,
//! on the ZOH steering of [`crate::steering::zoh`], so every edge is a path of the problem's
//! own discretisation).
//!
//! One iteration (the shared pieces are `kino.rs`'s):
//! 1. sample a state: with probability `goal_bias` the goal, else with probability
//!    `steering.path_bias` (once there is a path) a state near a knot of the best path
//!    (local refinement, see [`crate::settings::PATH_BIAS_SCALES`]), else uniform in the
//!    state box; one outside the box is discarded (counted in `rejected_out_of_bounds`),
//!    one inside an obstacle too (`rejected_collision`), and so is one through which no
//!    path can beat the best (informed sampling: the obstacle-free least cost root ->
//!    sample -> goal ball is at least the best goal vertex's; counted in `pruned`);
//! 2. near set: the k_n = ceil(k ln n) nearest vertices, n the vertices so far, by
//!    `steering.near`: Euclidean in x (or those within r_n = radius (ln n / n)^(1/NX)), or
//!    the k_n cheapest to steer from to the sample (`"cost-to-go"`, Webb & van den Berg's
//!    cost-to-go ball);
//! 3. choose parent: each near vertex v is priced by g(v) + the exact steering cost to the
//!    sample (skipped without solving when g(v) + rho N_min dt, a lower bound, cannot beat
//!    the best goal vertex; the steering prunes each N by rho N dt and the Gramian's energy
//!    bound); in order of that price, the first whose edge is valid (controls in bounds,
//!    each step through the [`crate::Stepper`]) is the parent;
//! 4. insert the vertex at the edge's end;
//! 5. rewire: each near vertex w (Euclidean: the same near set; cost-to-go: the k_n
//!    cheapest to steer to from the new vertex) that the new vertex reaches more cheaply by
//!    a valid edge takes it as parent; the costs of w's subtree follow (cost propagation),
//!    and w tries the goal connection again (step 6) at its new cost;
//! 6. goal connection: the least-cost ZOH transfer from the new vertex into the goal ball
//!    (its cheapest point), if valid and cheaper than every goal vertex, is a goal vertex;
//! 7. the goal vertex of least cost, if below the best path, is the new best path.
//!
//! Random numbers per iteration: the goal coin (only if `goal_bias` > 0), then for a state
//! that is not the goal the path-bias coin (only if `path_bias` > 0 and there is a path)
//! and the path-biased draw (knot, scale, NX offsets) or NX for a uniform state.

use nalgebra::SVector;
use ocp::{Problem, System};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::error::PlanError;
use crate::executor::{Executor, Iteration, Termination};
use crate::kino::{Graph, KinoCore, NewVertex};
use crate::observer::Observer;
use crate::planner::{Outcome, Planner, Step};
use crate::result::{PlanResult, Solution};
use crate::settings::{NearRule, PlannerAlgorithm, PlannerSettings};
use crate::steering::ZohEdge;
use crate::tree::Tree;

/// Kinodynamic RRT* for one linear problem and settings, validated up front.
///
/// The returned tree holds every vertex's current edge (rebuilt at the end, parents before
/// children); the indices of [`crate::PlannerEvent::NodeAdded`] refer to the tree during the
/// run, which also keeps the edges rewiring replaced.
#[derive(Debug, Clone)]
pub struct KrrtStarPlanner<const NX: usize, const NU: usize, S: System<NX, NU>> {
    core: KinoCore<NX, NU, S>,
}

/// One run of `krrt-star`.
#[derive(Debug)]
pub struct KrrtSearch<const NX: usize, const NU: usize> {
    graph: Graph<NX, NU>,
    /// Choose-parent candidates: (price, vertex, edge).
    cands: Vec<(f64, u32, ZohEdge<NX>)>,
    /// The best path's states, for path-biased samples.
    knots: Vec<SVector<f64, NX>>,
}

crate::kino::kino_accessors!(KrrtStarPlanner, PlannerAlgorithm::KrrtStar);

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Planner<NX, NU>
    for KrrtStarPlanner<NX, NU, S>
{
    type Search = KrrtSearch<NX, NU>;

    fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Self::Search {
        // At most one vertex and one goal vertex per iteration.
        let vertices = termination.node_capacity().saturating_mul(2);
        let graph = self.core.start_graph(x0, vertices);
        let cands = Vec::with_capacity(graph.near.capacity());
        // Paths are rarely longer; a longer one grows the buffer when it is found.
        let knots = Vec::with_capacity(1024);
        KrrtSearch {
            graph,
            cands,
            knots,
        }
    }

    crate::kino::kino_planner_common!();

    fn step<O: Observer<NX, NU> + ?Sized>(
        &self,
        search: &mut Self::Search,
        rng: &mut ChaCha8Rng,
        it: Iteration,
        observer: &mut O,
    ) -> Step {
        let core = &self.core;
        let problem = &core.problem;
        let graph = &mut search.graph;
        // 0. The goal connection from the root (first iteration only).
        if let Some(step) = core.connect_root(graph, it.best_cost, it.index, observer) {
            core.best_knots(graph, &mut search.knots);
            return step;
        }
        // 1. Sample.
        let bias = core.settings.goal_bias;
        let x_s = if bias > 0.0 && rng.random::<f64>() < bias {
            problem.goal
        } else {
            core.sample_state(&search.knots, rng)
        };
        if !problem.state_box.contains(&x_s) {
            graph.counters.rejected_out_of_bounds += 1;
            return Step::Continue;
        }
        if !problem.is_valid(&x_s) {
            graph.counters.rejected_collision += 1;
            return Step::Continue;
        }
        // Informed: a sample no path through which can beat the best goal vertex.
        let best_g = graph.best_goal_g();
        if best_g < f64::INFINITY && core.informed_bound(graph, &x_s, best_g) >= best_g {
            graph.counters.pruned += 1;
            return Step::Continue;
        }
        // 2. Near set.
        let n = graph.indexed();
        {
            let Graph {
                index,
                near,
                near_r2,
                scratch,
                ..
            } = graph;
            core.near(index, &x_s, n, near, near_r2, false, best_g, scratch);
        }
        // 3. Choose parent.
        let lb = core.steer.lower_bound();
        search.cands.clear();
        for k in 0..graph.near.len() {
            let i = graph.near[k].1;
            let v = &graph.v[i as usize];
            if v.g + lb >= best_g {
                graph.counters.pruned += 1;
                continue;
            }
            if let Some(e) = core.steer.steer(&v.x, &x_s, best_g - v.g) {
                search.cands.push((v.g + e.cost, i, e));
            }
        }
        search
            .cands
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut chosen = None;
        for k in 0..search.cands.len() {
            let (_, i, e) = search.cands[k];
            let x = graph.v[i as usize].x;
            if let Some((end, c)) = core.simulate(graph, &x, e.steps, &e.lam) {
                chosen = Some((i, end, core.edge(e.steps, e.lam, c)));
                break;
            }
        }
        let Some((parent, x_new, edge)) = chosen else {
            return Step::Continue;
        };
        // 4. Insert.
        let new = core.add_vertex(
            graph,
            NewVertex {
                parent,
                x: x_new,
                edge,
                goal: false,
            },
            it.index,
            observer,
        );
        // 5. Rewire. By the steering cost, the candidates are those cheap to reach from the
        // new vertex (a second query); Euclidean near sets are symmetric.
        let g_new = graph.v[new as usize].g;
        if core.params.near == NearRule::CostToGo {
            let n = graph.indexed();
            let Graph {
                index,
                near,
                near_r2_forward,
                scratch,
                ..
            } = graph;
            core.near(
                index,
                &x_new,
                n,
                near,
                near_r2_forward,
                true,
                best_g - g_new,
                scratch,
            );
        }
        for k in 0..graph.near.len() {
            let w = graph.near[k].1;
            if w == parent || w == 0 {
                continue;
            }
            let gw = graph.v[w as usize].g;
            if g_new + lb >= gw {
                continue;
            }
            let x_w = graph.v[w as usize].x;
            if let Some((_, edge)) = core.steer_from(graph, new, &x_w, gw - g_new)
                && g_new + edge.g < gw
            {
                core.reparent(graph, w, new, edge);
                // Cheaper now: its goal connection may beat the best.
                core.connect_goal(graph, w, it.best_cost, it.index, observer);
            }
        }
        // 6. Goal connection; 7. the outcome.
        core.connect_goal(graph, new, it.best_cost, it.index, observer);
        match core.improvement(graph) {
            Some((node, connected_steps)) => {
                core.best_knots(graph, &mut search.knots);
                Step::Improved {
                    node,
                    connected_steps,
                }
            }
            None => Step::Continue,
        }
    }
}
