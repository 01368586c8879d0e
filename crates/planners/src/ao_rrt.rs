//! Hauser & Zhou's AO-RRT: an RRT in state-cost space (x, w_c c) that keeps growing after the
//! first solution, samples costs below the best and prunes what cannot beat it.
//!
//! One iteration (the shared pieces are `search.rs`'s):
//! 1. sample (x, t) as every search planner does, and a cost c uniform in [0, c_best]
//!    (before the first solution [0, c_max], or, without `c_max`, no cost: the nearest node
//!    on (x, t) alone as in the paper);
//! 2. select the nearest indexed node. Its cost coordinate is w_c times what the node
//!    promises: with a fixed horizon on a linear system its cost so far plus the cost-to-go
//!    bound; with `heuristic = "incumbent-horizon"` (free horizon) its cost so far plus that
//!    bound at the best path's own N, N - depth steps on (the best cost where the ball is out
//!    of reach by then, the cost so far at depth >= N; the index is rebuilt when the ranking
//!    changes, and the heuristic never prunes); else its cost so far;
//! 3. extend with the best of `controls_per_extension` random controls;
//! 4. admit with branch and bound: a child whose cost plus the bound cannot beat the best
//!    is dropped;
//! 5. add it; 6. the goal connection, if set.
//!
//! At each improvement the nodes that can no longer beat the best path leave the index.
//!
//! Speed: almost all of AO-RRT's time is its nearest-neighbour queries, many of them from
//! samples (x, c) far from every node (few nodes are cheap where the state is far from the
//! start). The k-d index prunes them by bounding boxes and stays balanced
//! ([`crate::kd`]); with the heuristic, re-ranking rebuilds the index in one bulk build, and
//! only when the best path's N or cost has moved by more than `ao_rrt.rerank_tolerance`.

use nalgebra::SVector;
use ocp::{Problem, System};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::bounds::{ToGo, bound_in, to_go_table};
use crate::error::PlanError;
use crate::executor::{Executor, Iteration, Termination};
use crate::index::MetricIndex;
use crate::observer::Observer;
use crate::planner::{Outcome, Planner, Step};
use crate::result::{PlanResult, Solution};
use crate::search::{Core, NodeStatus, SearchState};
use crate::settings::{PlannerAlgorithm, PlannerSettings, RankingHeuristic};
use crate::tree::Tree;

crate::search::search_planner!(
    /// AO-RRT for one problem and settings, validated up front.
    ///
    /// The returned tree keeps every node, pruned ones included.
    AoRrtPlanner,
    AoRrtIn,
    PlannerAlgorithm::AoRrt
);

/// The incumbent-horizon ranking: the bound table up to the best path's N (grown at
/// improvements), that N and that cost.
#[derive(Debug)]
struct Ranking<const NX: usize> {
    table: Vec<ToGo<NX>>,
    n_best: u32,
    c_best: f64,
}

/// One AO-RRT run.
struct AoSearch<const NX: usize, const NU: usize, const D: usize> {
    state: SearchState<NX, NU, D>,
    /// Before the first solution without `c_max`: the index on (x, t) alone.
    pre: MetricIndex<D>,
    ranking: Ranking<NX>,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>, const D: usize>
    AoRrtIn<'_, NX, NU, S, D>
{
    /// Whether nodes are ranked by more than their cost so far.
    fn ranked(&self) -> bool {
        !self.core.to_go.is_empty() || self.incumbent_rank()
    }

    fn incumbent_rank(&self) -> bool {
        self.core.settings.heuristic == RankingHeuristic::IncumbentHorizon
    }

    /// Without `c_max`, the search is on (x, t) alone until the first solution.
    fn paper_like(&self) -> bool {
        self.core.settings.ao_rrt_params().c_max.is_none()
    }

    /// What a node promises: cost so far plus the fixed horizon's cost-to-go bound, or with
    /// the incumbent-horizon heuristic the bound at the best path's N (a node that cannot
    /// reach the ball by then ranks as the best cost; one at depth >= N as its cost so far).
    #[inline]
    fn rank(&self, ranking: &Ranking<NX>, x: &SVector<f64, NX>, depth: u32, cost: f64) -> f64 {
        if !self.incumbent_rank() {
            return cost + self.core.bound_at(x, depth);
        }
        if depth >= ranking.n_best {
            return cost;
        }
        let p = &self.core.problem;
        let h = bound_in(
            &ranking.table,
            &p.goal,
            p.goal_tol,
            x,
            ranking.n_best - depth,
        );
        if h.is_finite() {
            cost + h
        } else {
            cost.max(ranking.c_best)
        }
    }

    /// Where a node is indexed: its cost coordinate is w_c times what it promises when nodes
    /// are ranked (so cost samples in [0, c_best] pick nodes by that rather than by what
    /// they spent, as in A*), else its cost.
    #[inline]
    fn node_point(
        &self,
        ranking: &Ranking<NX>,
        x: &SVector<f64, NX>,
        depth: f64,
        cost: f64,
        with_cost: bool,
    ) -> [f64; D] {
        let f = if self.ranked() {
            self.rank(ranking, x, depth as u32, cost)
        } else {
            cost
        };
        self.core.point(x, depth, f, with_cost)
    }

    /// Whether node `i` can no longer lead to a path cheaper than `best_cost`.
    #[inline]
    fn beaten(&self, tree: &Tree<NX, NU>, i: usize, best_cost: f64) -> bool {
        let n = tree.node(i);
        n.cost + self.core.bound_at(&n.x, n.depth) >= best_cost
    }

    /// Rebuild the index with every active node at its current point.
    fn reindex(&self, search: &mut AoSearch<NX, NU, D>) {
        let state = &mut search.state;
        let (tree, ranking) = (&state.tree, &search.ranking);
        let points = state
            .status
            .iter()
            .enumerate()
            .filter(|(_, s)| **s == NodeStatus::Active)
            .map(|(i, _)| {
                let n = tree.node(i);
                let p = self.node_point(ranking, &n.x, f64::from(n.depth), n.cost, true);
                (i as u32, p)
            });
        state.index.build_from(points);
    }
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>, const D: usize> Planner<NX, NU>
    for AoRrtIn<'_, NX, NU, S, D>
{
    type Search = AoSearch<NX, NU, D>;

    fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Self::Search {
        let ranking = Ranking {
            table: Vec::new(),
            n_best: u32::MAX,
            c_best: f64::INFINITY,
        };
        let root = self.node_point(&ranking, x0, 0.0, 0.0, true);
        let state = self.core.start_search(x0, termination, &root, false);
        let capacity = if self.paper_like() {
            termination.node_capacity()
        } else {
            0
        };
        let mut pre = MetricIndex::new(self.core.settings.nearest, capacity);
        if self.paper_like() {
            pre.insert(0, &self.core.point(x0, 0.0, 0.0, false));
        }
        AoSearch {
            state,
            pre,
            ranking,
        }
    }

    fn tree(search: &Self::Search) -> &Tree<NX, NU> {
        &search.state.tree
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
        let solved = it.best_cost < f64::INFINITY;
        // 1. Sample.
        let (x_s, t_s) = core.sample_state(rng);
        let pre_phase = self.paper_like() && !solved;
        let c_s = if pre_phase {
            0.0
        } else {
            let top = if solved {
                it.best_cost
            } else {
                core.settings.ao_rrt_params().c_max.unwrap_or(0.0)
            };
            rng.random::<f64>() * top
        };
        let q = core.point(&x_s, t_s, c_s, !pre_phase);
        // 2. Select.
        let selected = if pre_phase {
            search.pre.nearest(&q).map(|n| n.0 as usize)
        } else {
            search.state.index.nearest(&q).map(|n| n.0 as usize)
        };
        let Some(near) = selected else {
            return Step::Exhausted;
        };
        // 3. Extend.
        let ranking = &search.ranking;
        let u = core.extend(&mut search.state, near, &q, it.best_cost, rng, |x, d, s| {
            self.node_point(ranking, x, d, s, !pre_phase)
        });
        let Some(u) = u else {
            return Step::Continue;
        };
        // 4. Admit.
        let parent_depth = search.state.tree.node(near).depth;
        let child = core.admit(
            &mut search.state,
            parent_depth,
            it.best_cost,
            true,
            |x, d, s| self.node_point(ranking, x, d, s, true),
        );
        let Some(child) = child else {
            return Step::Continue;
        };
        // 5. Add.
        let new = core.add(&mut search.state, near, it.index, u, &child, observer);
        if pre_phase && !child.at_end {
            let p = core.point(&child.x, f64::from(child.depth), 0.0, false);
            search.pre.insert(new as u32, &p);
        }
        // 6. Goal connection, and the outcome.
        core.conclude(&mut search.state, new, &child, it, observer)
    }

    fn improved(&self, search: &mut Self::Search, node: usize, best_cost: f64) {
        if self.incumbent_rank() {
            // The ranking aims at the best path's horizon N and cost. Every indexed point
            // moves with it, so it is renewed (one bulk build) only when N or the cost has
            // moved by more than `rerank_tolerance` since the last renewal: between
            // renewals nodes are ranked towards a slightly stale N and cost (the table grows
            // here, with the new best path's allocations).
            let tol = self.core.settings.ao_rrt_params().rerank_tolerance;
            let n = search.state.tree.node(node).depth;
            let r = &mut search.ranking;
            let moved = f64::from(n.abs_diff(r.n_best)) > tol * f64::from(r.n_best);
            if r.n_best == u32::MAX || moved || best_cost < (1.0 - tol) * r.c_best {
                r.n_best = n;
                r.c_best = best_cost;
                if r.table.len() <= n as usize {
                    let upto = n.max(2 * r.table.len() as u32);
                    r.table = to_go_table(&self.core.problem, upto);
                }
                self.reindex(search);
            }
        }
        search.pre.clear();
        // Branch and bound: what cannot beat the new best leaves the index.
        let state = &mut search.state;
        for i in 0..state.tree.len() {
            if state.status[i] == NodeStatus::Active && self.beaten(&state.tree, i, best_cost) {
                let n = *state.tree.node(i);
                let p = self.node_point(&search.ranking, &n.x, f64::from(n.depth), n.cost, true);
                state.deactivate(i, &p);
                state.counters.pruned += 1;
            }
        }
    }

    fn finish(&self, search: Self::Search, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
        search.state.into_outcome(best)
    }
}
