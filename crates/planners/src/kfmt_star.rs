//! Kinodynamic FMT* with exact steering for linear systems (Schmerling, Janson & Pavone,
//! CDC 2015, on the ZOH steering of [`crate::steering::zoh`]): a batch of n state samples
//! explored in order of cost-to-come by a lazy dynamic-programming wave.
//!
//! The first iteration draws the batch: `steering.samples` states uniform in the state box
//! (those inside an obstacle are discarded and counted in `rejected_collision`) plus the goal
//! state; the root is the only open vertex. Every iteration then expands the open vertex z
//! of least cost:
//! 1. for each unvisited sample x among z's neighbours (the k_n = ceil(k ln n) nearest,
//!    Euclidean in x, or those within r_n = radius (ln n / n)^(1/NX)), the open neighbour y
//!    of x with the least g(y) + exact steering cost to x is its only candidate parent
//!    (FMT*'s laziness): if that edge is valid (controls in bounds, each step through the
//!    [`crate::Stepper`]) x joins the tree, else it stays unvisited;
//! 2. each new vertex tries the goal connection (the least-cost ZOH transfer into the goal
//!    ball);
//! 3. z is closed and the new vertices open.
//!
//! The run is exhausted when no vertex is open, or when the cheapest open vertex costs at
//! least the best goal vertex (every later vertex costs at least as much, so nothing
//! cheaper can follow). Iterations are expansions: `max_iter` must reach about n for the
//! wave to cover the batch.
//!
//! Random numbers: the first iteration draws the batch, NX per sample; the others none.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::SVector;
use ocp::{Problem, System};
use rand_chacha::ChaCha8Rng;

use crate::error::PlanError;
use crate::executor::{Executor, Iteration, Termination};
use crate::index::MetricIndex;
use crate::kino::{Graph, KinoCore, NONE, NewVertex};
use crate::observer::Observer;
use crate::planner::{Outcome, Planner, Step};
use crate::result::{PlanResult, Solution};
use crate::settings::{PlannerAlgorithm, PlannerSettings};
use crate::tree::Tree;

/// Kinodynamic FMT* for one linear problem and settings, validated up front.
///
/// The returned tree holds every vertex's edge (vertices never change parent).
#[derive(Debug, Clone)]
pub struct KfmtStarPlanner<const NX: usize, const NU: usize, S: System<NX, NU>> {
    core: KinoCore<NX, NU, S>,
}

crate::kino::kino_accessors!(KfmtStarPlanner, PlannerAlgorithm::KfmtStar);

/// Where a sample stands in the wave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Status {
    Unvisited,
    Open,
    Closed,
}

/// An open vertex in the heap: least cost first, lowest sample on ties.
#[derive(Debug, Clone, Copy)]
struct Open {
    g: f64,
    sample: u32,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: reverse.
        other
            .g
            .total_cmp(&self.g)
            .then(other.sample.cmp(&self.sample))
    }
}

/// One run of `kfmt-star`.
#[derive(Debug)]
pub struct KfmtSearch<const NX: usize, const NU: usize> {
    graph: Graph<NX, NU>,
    /// The batch (sample 0 is the root), its index, each sample's status and vertex.
    samples: Vec<SVector<f64, NX>>,
    index: MetricIndex<NX>,
    status: Vec<Status>,
    vertex: Vec<u32>,
    open: BinaryHeap<Open>,
    sampled: bool,
    /// z's unvisited neighbours, x's neighbours, the samples opened by this expansion.
    around_z: Vec<(f64, u32)>,
    around_x: Vec<(f64, u32)>,
    opened: Vec<u32>,
    r2_z: f64,
    r2_x: f64,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> KfmtStarPlanner<NX, NU, S> {
    /// Draw the batch and index it.
    fn draw(&self, search: &mut KfmtSearch<NX, NU>, rng: &mut ChaCha8Rng) {
        let p = &self.core.problem;
        for _ in 0..self.core.params.samples() {
            let x = p.state_box.sample(rng);
            if p.is_valid(&x) {
                search.samples.push(x);
            } else {
                search.graph.counters.rejected_collision += 1;
            }
        }
        if p.is_valid(&p.goal) {
            search.samples.push(p.goal);
        }
        for (i, x) in search.samples.iter().enumerate() {
            search.index.insert(i as u32, &crate::kino::point(x));
        }
        search
            .status
            .resize(search.samples.len(), Status::Unvisited);
        search.vertex.resize(search.samples.len(), NONE);
        search.status[0] = Status::Open;
        search.vertex[0] = 0;
        search.open.push(Open { g: 0.0, sample: 0 });
        search.sampled = true;
    }
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Planner<NX, NU>
    for KfmtStarPlanner<NX, NU, S>
{
    type Search = KfmtSearch<NX, NU>;

    fn start(&self, x0: &SVector<f64, NX>, _termination: &Termination) -> Self::Search {
        let n = self.core.params.samples() as usize + 2;
        // Every sample may become a vertex, each with a goal vertex.
        let graph = self.core.start_graph(x0, 2 * n);
        let mut samples = Vec::with_capacity(n);
        samples.push(*x0);
        KfmtSearch {
            graph,
            samples,
            index: MetricIndex::new(self.core.settings.nearest, n),
            status: Vec::with_capacity(n),
            vertex: Vec::with_capacity(n),
            open: BinaryHeap::with_capacity(n),
            sampled: false,
            around_z: Vec::with_capacity(n),
            around_x: Vec::with_capacity(n),
            opened: Vec::with_capacity(n),
            r2_z: self.core.initial_r2(),
            r2_x: self.core.initial_r2(),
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
        if !search.sampled {
            self.draw(search, rng);
        }
        let n = search.samples.len();
        if let Some(step) = core.connect_root(&mut search.graph, it.best_cost, it.index, observer) {
            return step;
        }
        // The open vertex of least cost.
        let Some(Open { g: g_z, sample: z }) = search.open.pop() else {
            return Step::Exhausted;
        };
        if g_z >= search.graph.best_goal_g() {
            return Step::Exhausted;
        }
        let lb = core.steer.lower_bound();
        let x_z = search.samples[z as usize];
        core.near(
            &search.index,
            &x_z,
            n,
            &mut search.around_z,
            &mut search.r2_z,
        );
        search.opened.clear();
        for k in 0..search.around_z.len() {
            let x = search.around_z[k].1;
            if search.status[x as usize] != Status::Unvisited {
                continue;
            }
            let target = search.samples[x as usize];
            core.near(
                &search.index,
                &target,
                n,
                &mut search.around_x,
                &mut search.r2_x,
            );
            // The cheapest open neighbour, by its exact steering cost.
            let best_g = search.graph.best_goal_g();
            let mut pick = None;
            let mut price = best_g;
            for j in 0..search.around_x.len() {
                let y = search.around_x[j].1;
                if search.status[y as usize] != Status::Open {
                    continue;
                }
                let vy = search.vertex[y as usize];
                let v = &search.graph.v[vy as usize];
                if v.g + lb >= price {
                    search.graph.counters.pruned += 1;
                    continue;
                }
                if let Some(e) = core.steer.steer(&v.x, &target, price - v.g) {
                    price = v.g + e.cost;
                    pick = Some((vy, e));
                }
            }
            let Some((vy, e)) = pick else {
                continue;
            };
            let from = search.graph.v[vy as usize].x;
            let Some((end, c)) = core.simulate(&mut search.graph, &from, e.steps, &e.lam) else {
                continue;
            };
            let edge = core.edge(e.steps, e.lam, c);
            let new = core.add_vertex(
                &mut search.graph,
                NewVertex {
                    parent: vy,
                    x: end,
                    edge,
                    goal: false,
                },
                it.index,
                observer,
            );
            search.vertex[x as usize] = new;
            search.opened.push(x);
            core.connect_goal(&mut search.graph, new, it.best_cost, it.index, observer);
        }
        search.status[z as usize] = Status::Closed;
        for k in 0..search.opened.len() {
            let x = search.opened[k];
            search.status[x as usize] = Status::Open;
            let g = search.graph.v[search.vertex[x as usize] as usize].g;
            search.open.push(Open { g, sample: x });
        }
        match core.improvement(&mut search.graph) {
            Some((node, connected_steps)) => Step::Improved {
                node,
                connected_steps,
            },
            None => Step::Continue,
        }
    }
}
