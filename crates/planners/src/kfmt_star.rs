//! Kinodynamic FMT* with exact steering for linear systems (Schmerling, Janson & Pavone,
//! CDC 2015, on the ZOH steering of [`crate::steering::zoh`]): a batch of n state samples
//! explored in order of cost-to-come by a lazy dynamic-programming wave.
//!
//! The first iteration draws the batch: `steering.samples` states uniform in the state box
//! (those inside an obstacle are discarded and counted in `rejected_collision`) plus the goal
//! state; the root is the only open vertex. Every iteration then expands the open vertex z
//! of least cost:
//! 1. for each unvisited sample x among z's neighbours (by `steering.near`: the k_n =
//!    ceil(k ln n) nearest, Euclidean in x, or those within r_n = radius (ln n / n)^(1/NX);
//!    or the k_n cheapest to steer to from z, `"cost-to-go"`), the open neighbour y of x
//!    (Euclidean, or the k_n cheapest to steer from to x) with the least g(y) + exact
//!    steering cost to x is its only candidate parent (FMT*'s laziness): if that edge is
//!    valid (controls in bounds, each step through the [`crate::Stepper`]) x joins the
//!    tree, else it stays unvisited. With `"cost-to-go"` x's backward set is computed
//!    once per wave and kept (x, while unvisited, is asked again by each later neighbour
//!    expanded), and its open neighbours are tried in order of g(y) + their steering cost
//!    with the bounds ignored (a lower bound of the edge's), stopping at the first that
//!    cannot beat the best so far: the pick is the same, at a seventh of the time on the
//!    forest;
//! 2. each new vertex tries the goal connection (the least-cost ZOH transfer into the goal
//!    ball);
//! 3. z is closed and the new vertices open.
//!
//! A wave ends when no vertex is open, or when the cheapest open vertex costs at least the
//! best goal vertex (every later vertex costs at least as much, so nothing cheaper can
//! follow). With `steering.batches` = 1 (FMT*) the run is then exhausted. With more, the
//! next iteration draws another batch of `samples` states — informed (a state through
//! which no path can beat the best goal vertex is discarded, counted in `pruned`), a share
//! `steering.path_bias` of them near a knot of the best path
//! ([`crate::settings::PATH_BIAS_SCALES`]; one outside the state box is discarded, counted
//! in `rejected_out_of_bounds`) — and the wave starts afresh from the root over every state
//! so far (the goal vertices found stay: each is a path). Iterations are expansions and
//! draws: `max_iter` must reach about the states of every batch for the waves to cover
//! them.
//!
//! Random numbers: a drawing iteration takes NX per uniform sample, or the path-bias coin
//! (only if path_bias > 0 and there is a path) and then NX or the path-biased draw (knot,
//! scale, NX offsets); the others none.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::SVector;
use ocp::{Problem, System};
use rand_chacha::ChaCha8Rng;

use crate::error::PlanError;
use crate::executor::RESERVE_LIMIT;
use crate::executor::{Executor, Iteration, Termination};
use crate::index::MetricIndex;
use crate::kino::{Graph, KinoCore, NONE, NearScratch, NewVertex};
use crate::observer::Observer;
use crate::planner::{Outcome, Planner, Step};
use crate::result::{PlanResult, Solution};
use crate::settings::{NearRule, PlannerAlgorithm, PlannerSettings};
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
    /// x's open neighbours as (lower bound of g(y) + edge cost, vertex of y).
    candidates: Vec<(f64, u32)>,
    /// `"cost-to-go"`: each sample's backward near set in this wave, computed once (a
    /// sample that stays unvisited is asked again by every later neighbour expanded): its
    /// start in `back_pool` (`usize::MAX`: not yet) and length.
    back_start: Vec<usize>,
    back_len: Vec<u32>,
    back_pool: Vec<(f64, u32)>,
    opened: Vec<u32>,
    r2_z: f64,
    r2_x: f64,
    /// Cost-to-go scratch over the samples, and the wave's cost radius (`"cost-to-go"`:
    /// one radius for the whole wave, so that x is a forward neighbour of y exactly when y
    /// is a backward neighbour of x, as FMT*'s lazy connection assumes).
    scratch: NearScratch,
    wave_r: f64,
    /// Batches drawn, and the best path's states when the last was drawn.
    batches: u32,
    knots: Vec<SVector<f64, NX>>,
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
        forget_near_sets(search);
        search.status[0] = Status::Open;
        search.vertex[0] = 0;
        search.open.push(Open { g: 0.0, sample: 0 });
        search.sampled = true;
        search.batches = 1;
        self.calibrate(search);
    }

    /// The wave's cost radius (`"cost-to-go"` only): the median over up to 32 samples
    /// (evenly spaced, no random numbers) of the cost to their k_n-th cheapest forward
    /// neighbour.
    fn calibrate(&self, search: &mut KfmtSearch<NX, NU>) {
        let core = &self.core;
        if core.params.near != NearRule::CostToGo {
            return;
        }
        let n = search.samples.len();
        let probes = n.min(32);
        let mut kth = [0.0f64; 32];
        for (j, slot) in kth.iter_mut().enumerate().take(probes) {
            let x = search.samples[j * n / probes];
            core.near_by_cost(
                &search.index,
                &x,
                n,
                &mut search.around_x,
                &mut search.r2_x,
                true,
                f64::INFINITY,
                &mut search.scratch,
            );
            *slot = search.around_x.iter().map(|e| e.0).fold(0.0, f64::max);
        }
        let kth = &mut kth[..probes];
        kth.sort_unstable_by(f64::total_cmp);
        search.wave_r = kth[probes / 2];
    }

    /// Draw the next batch (informed, a share near the best path), index it, and restart
    /// the wave from the root over every sample.
    fn next_batch(&self, search: &mut KfmtSearch<NX, NU>, rng: &mut ChaCha8Rng) {
        let core = &self.core;
        let p = &core.problem;
        let best_g = search.graph.best_goal_g();
        core.best_knots(&search.graph, &mut search.knots);
        for _ in 0..core.params.samples() {
            let x = core.sample_state(&search.knots, rng);
            let counters = &mut search.graph.counters;
            if !p.state_box.contains(&x) {
                counters.rejected_out_of_bounds += 1;
            } else if !p.is_valid(&x) {
                counters.rejected_collision += 1;
            } else if best_g < f64::INFINITY
                && core.informed_bound(&search.graph, &x, best_g) >= best_g
            {
                // `counters` is not held across the bound, which reads the graph.
                search.graph.counters.pruned += 1;
            } else {
                let i = search.samples.len() as u32;
                search.samples.push(x);
                search.index.insert(i, &crate::kino::point(&x));
            }
        }
        let n = search.samples.len();
        search.status.clear();
        search.status.resize(n, Status::Unvisited);
        search.vertex.clear();
        search.vertex.resize(n, NONE);
        forget_near_sets(search);
        search.status[0] = Status::Open;
        search.vertex[0] = 0;
        search.open.clear();
        search.open.push(Open { g: 0.0, sample: 0 });
        search.batches += 1;
        self.calibrate(search);
    }
}

/// Most (cost, sample) entries the per-wave near-set cache holds (16 bytes each: 256 MiB);
/// beyond it a sample's backward set is recomputed each time it is asked for, as without the
/// cache (same picks, only slower).
const NEAR_CACHE_LIMIT: usize = 1 << 24;

/// Forget every sample's cached backward near set (a new wave: new states, a new radius).
fn forget_near_sets<const NX: usize, const NU: usize>(search: &mut KfmtSearch<NX, NU>) {
    let n = search.samples.len();
    search.back_pool.clear();
    search.back_start.clear();
    search.back_start.resize(n, usize::MAX);
    search.back_len.clear();
    search.back_len.resize(n, 0);
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Planner<NX, NU>
    for KfmtStarPlanner<NX, NU, S>
{
    type Search = KfmtSearch<NX, NU>;

    fn start(&self, x0: &SVector<f64, NX>, _termination: &Termination) -> Self::Search {
        let params = &self.core.params;
        let batches = params.batches() as usize;
        let n = (params.samples() as usize * batches + 2).min(RESERVE_LIMIT);
        // Every wave may make each sample so far a vertex, each with a goal vertex.
        let graph = self.core.start_graph(x0, (2 * n).saturating_mul(batches));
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
            candidates: Vec::with_capacity(n),
            back_start: Vec::with_capacity(n),
            back_len: Vec::with_capacity(n),
            back_pool: Vec::new(),
            opened: Vec::with_capacity(n),
            r2_z: self.core.initial_r2(),
            r2_x: self.core.initial_r2(),
            scratch: NearScratch::with_capacity(n),
            wave_r: f64::INFINITY,
            batches: 0,
            knots: Vec::with_capacity(if batches > 1 { 1024 } else { 0 }),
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
        // The open vertex of least cost; at a wave's end the next batch, if any.
        let next = search.open.pop();
        let Some(Open { g: _, sample: z }) = next.filter(|o| o.g < search.graph.best_goal_g())
        else {
            if search.batches < core.params.batches() {
                self.next_batch(search, rng);
                return Step::Continue;
            }
            return Step::Exhausted;
        };
        let lb = core.steer.lower_bound();
        let x_z = search.samples[z as usize];
        let by_cost = core.params.near == NearRule::CostToGo;
        if by_cost {
            core.within_cost(
                &search.index,
                &x_z,
                search.wave_r,
                true,
                &mut search.around_z,
                &mut search.scratch,
            );
        } else {
            core.near(
                &search.index,
                &x_z,
                n,
                &mut search.around_z,
                &mut search.r2_z,
                true,
                f64::INFINITY,
                &mut search.scratch,
            );
        }
        search.opened.clear();
        for k in 0..search.around_z.len() {
            let x = search.around_z[k].1;
            if search.status[x as usize] != Status::Unvisited {
                continue;
            }
            let target = search.samples[x as usize];
            if by_cost {
                let xi = x as usize;
                if search.back_start[xi] == usize::MAX {
                    core.within_cost(
                        &search.index,
                        &target,
                        search.wave_r,
                        false,
                        &mut search.around_x,
                        &mut search.scratch,
                    );
                    if search.back_pool.len() + search.around_x.len() <= NEAR_CACHE_LIMIT {
                        search.back_start[xi] = search.back_pool.len();
                        search.back_len[xi] = search.around_x.len() as u32;
                        search.back_pool.extend_from_slice(&search.around_x);
                    }
                }
            } else {
                core.near(
                    &search.index,
                    &target,
                    n,
                    &mut search.around_x,
                    &mut search.r2_x,
                    false,
                    f64::INFINITY,
                    &mut search.scratch,
                );
            }
            // The cheapest open neighbour, by its exact steering cost. With cost-to-go near
            // sets each candidate's key is its steering cost with the bounds ignored, a lower
            // bound of the bounded one: candidates are tried cheapest bound first, and one
            // whose bound cannot beat the best so far is skipped unsolved (the pick is the
            // same, as `steer` only returns edges cheaper than its budget).
            let best_g = search.graph.best_goal_g();
            search.candidates.clear();
            let s = search.back_start[x as usize];
            let near: &[(f64, u32)] = if by_cost && s != usize::MAX {
                &search.back_pool[s..s + search.back_len[x as usize] as usize]
            } else {
                &search.around_x
            };
            for &(key, y) in near {
                if search.status[y as usize] != Status::Open {
                    continue;
                }
                let vy = search.vertex[y as usize];
                let g = search.graph.v[vy as usize].g;
                let bound = g + if by_cost { key } else { lb };
                search.candidates.push((bound, vy));
            }
            if by_cost {
                search
                    .candidates
                    .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            }
            let mut pick = None;
            let mut price = best_g;
            for j in 0..search.candidates.len() {
                let (bound, vy) = search.candidates[j];
                if bound >= price {
                    if by_cost {
                        // Sorted: every later candidate is bounded above `price` too.
                        search.graph.counters.pruned += search.candidates.len() - j;
                        break;
                    }
                    search.graph.counters.pruned += 1;
                    continue;
                }
                let v = &search.graph.v[vy as usize];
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
