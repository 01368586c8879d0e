//! Li, Littlefield & Bekris's Stable Sparse RRT: best-near selection, Monte-Carlo
//! propagation, witnesses that keep one node each, branch and bound.
//!
//! One iteration (the shared pieces are `search.rs`'s):
//! 1. sample (x, t) as every search planner does;
//! 2. select the cheapest active node (by cost, plus the fixed horizon's bound on a linear
//!    system) within `selection_radius` of the sample, else the nearest;
//! 3. extend with the best of `controls_per_extension` random controls, each held for
//!    1..=`max_steps` steps;
//! 4. admit with branch and bound; then keep the child only if it is cheaper than its
//!    witness's representative (within `pruning_radius`; else it founds a new witness);
//! 5. add it: the old representative leaves the active set and inactive leaves are removed,
//!    recursively; 6. the goal connection, if set.
//!
//! At each improvement every active node that can no longer beat the best path leaves the
//! active set, and the leaves among them are removed.

use nalgebra::SVector;
use ocp::{Problem, System};
use rand_chacha::ChaCha8Rng;

use crate::error::PlanError;
use crate::executor::{Executor, Iteration, Termination};
use crate::index::MetricIndex;
use crate::observer::Observer;
use crate::planner::{Outcome, Planner, Step};
use crate::result::{PlanResult, Solution};
use crate::search::{Admitted, Core, NONE, NodeStatus, SearchState};
use crate::settings::{PlannerAlgorithm, PlannerSettings};
use crate::tree::Tree;

crate::search::search_planner!(
    /// SST for one problem and settings, validated up front.
    ///
    /// The returned tree holds the nodes that were not removed (renumbered in insertion order);
    /// the indices of [`crate::PlannerEvent::NodeAdded`] refer to the tree during the run, which
    /// also held the removed ones.
    SstPlanner,
    SstIn,
    PlannerAlgorithm::Sst
);

/// One SST run.
struct SstSearch<const NX: usize, const NU: usize, const D: usize> {
    state: SearchState<NX, NU, D>,
    /// The witnesses' points, and each one's representative node.
    witnesses: MetricIndex<D>,
    reps: Vec<u32>,
    /// The best path's end (never removed).
    pinned: u32,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>, const D: usize> SstIn<'_, NX, NU, S, D> {
    fn node_point(&self, x: &SVector<f64, NX>, depth: f64, cost: f64) -> [f64; D] {
        self.core.point(x, depth, cost, true)
    }

    /// Best-near selection: the cheapest active node within `selection_radius` of `q`
    /// (ranked by cost plus the fixed horizon's bound where there is one; the lowest index on
    /// ties), else the nearest.
    fn select(&self, state: &SearchState<NX, NU, D>, q: &[f64; D]) -> Option<usize> {
        let r = self.core.settings.sst_params().selection_radius;
        let ranked = !self.core.to_go.is_empty();
        let mut sel: Option<(u32, f64)> = None;
        state.index.within(q, r * r, |i, _| {
            let n = state.tree.node(i as usize);
            let c = if ranked {
                n.cost + self.core.bound_at(&n.x, n.depth)
            } else {
                n.cost
            };
            if sel.is_none_or(|(j, cj)| c < cj || (c == cj && i < j)) {
                sel = Some((i, c));
            }
        });
        sel.map(|s| s.0)
            .or_else(|| state.index.nearest(q).map(|n| n.0))
            .map(|i| i as usize)
    }

    /// The child's witness (a new one if none is within `pruning_radius`), unless the
    /// witness's representative is at most as cheap and the child does not improve the
    /// best path (then `None`: the child is dominated).
    fn witness(&self, search: &mut SstSearch<NX, NU, D>, child: &Admitted<NX, D>) -> Option<u32> {
        let r = self.core.settings.sst_params().pruning_radius;
        let witness = match search.witnesses.nearest(&child.point) {
            Some((w, d2)) if d2 <= r * r => w,
            _ => {
                let w = search.reps.len() as u32;
                search.witnesses.insert(w, &child.point);
                search.reps.push(NONE);
                w
            }
        };
        let rep = search.reps[witness as usize];
        if rep != NONE && search.state.tree.node(rep as usize).cost <= child.cost && !child.improves
        {
            return None;
        }
        Some(witness)
    }

    /// Node `i` leaves the active set; it and its ancestors are removed while they are
    /// inactive leaves.
    fn retire(&self, search: &mut SstSearch<NX, NU, D>, i: usize) {
        let n = *search.state.tree.node(i);
        let p = self.node_point(&n.x, f64::from(n.depth), n.cost);
        search.state.deactivate(i, &p);
        search.state.remove_dead_leaves(i, search.pinned);
    }
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>, const D: usize> Planner<NX, NU>
    for SstIn<'_, NX, NU, S, D>
{
    type Search = SstSearch<NX, NU, D>;

    fn start(&self, x0: &SVector<f64, NX>, termination: &Termination) -> Self::Search {
        let root = self.node_point(x0, 0.0, 0.0);
        let state = self.core.start_search(x0, termination, &root, true);
        let capacity = termination.node_capacity() / 4;
        let mut witnesses = MetricIndex::new(self.core.settings.nearest, capacity);
        witnesses.insert(0, &root);
        let mut reps = Vec::with_capacity(capacity);
        reps.push(0);
        SstSearch {
            state,
            witnesses,
            reps,
            pinned: NONE,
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
        // 1. Sample.
        let (x_s, t_s) = core.sample_state(rng);
        let q = core.point(&x_s, t_s, 0.0, true);
        // 2. Select.
        let Some(near) = self.select(&search.state, &q) else {
            return Step::Exhausted;
        };
        // 3. Extend.
        let place = |x: &SVector<f64, NX>, d: f64, s: f64| self.node_point(x, d, s);
        let Some(u) = core.extend(&mut search.state, near, &q, it.best_cost, rng, place) else {
            return Step::Continue;
        };
        // 4. Admit: branch and bound, then the witness.
        let parent_depth = search.state.tree.node(near).depth;
        let Some(child) = core.admit(&mut search.state, parent_depth, it.best_cost, true, place)
        else {
            return Step::Continue;
        };
        let Some(witness) = self.witness(search, &child) else {
            search.state.counters.pruned += 1;
            return Step::Continue;
        };
        // 5. Add; the witness's old representative retires.
        let new = core.add(&mut search.state, near, it.index, u, &child, observer);
        let rep = search.reps[witness as usize];
        if rep != NONE {
            self.retire(search, rep as usize);
        }
        search.reps[witness as usize] = new as u32;
        // 6. Goal connection, and the outcome.
        core.conclude(&mut search.state, new, &child, it, observer)
    }

    fn improved(&self, search: &mut Self::Search, node: usize, best_cost: f64) {
        search.pinned = node as u32;
        // Branch and bound: what cannot beat the new best leaves the active set.
        for i in 0..search.state.tree.len() {
            let n = search.state.tree.node(i);
            if search.state.status[i] == NodeStatus::Active
                && n.cost + self.core.bound_at(&n.x, n.depth) >= best_cost
            {
                let n = *n;
                let p = self.node_point(&n.x, f64::from(n.depth), n.cost);
                search.state.deactivate(i, &p);
                search.state.counters.pruned += 1;
                search.state.remove_dead_leaves(i, search.pinned);
            }
        }
    }

    fn finish(&self, search: Self::Search, best: Option<Solution<NX, NU>>) -> Outcome<NX, NU> {
        search.state.into_outcome(best)
    }
}
