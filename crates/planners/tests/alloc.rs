//! No heap allocation per iteration of the planner loop (own file: the counting allocator
//! is global to this test binary).
//!
//! An observer reads this thread's allocation counter at every event, so the allocations of
//! the iterations between two events (including rejected ones) are charged to the later event.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ocp::IntegratorKind;
use ocp::spec::NearestKind;
use planners::{Observer, PaperPlanner, Planner, PlannerConfig, PlannerEvent};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations charged to node-added events (tree growth and the loop) and to solution
/// improvements (building the new best path), recorded without allocating.
struct AllocationProbe {
    last: u64,
    node_events: usize,
    allocating_node_events: Vec<(usize, u64)>,
    improvements: usize,
}

impl AllocationProbe {
    fn new() -> Self {
        Self {
            last: 0,
            node_events: 0,
            allocating_node_events: Vec::with_capacity(10_000),
            improvements: 0,
        }
    }
}

impl Observer<2, 1> for AllocationProbe {
    fn observe(&mut self, event: &PlannerEvent<'_, 2, 1>) {
        let now = allocations();
        let delta = now - self.last;
        match event {
            PlannerEvent::NodeAdded { iteration, .. } => {
                self.node_events += 1;
                if delta > 0 && self.node_events > 1 {
                    self.allocating_node_events.push((*iteration, delta));
                }
            }
            PlannerEvent::SolutionImproved { .. } => self.improvements += 1,
            PlannerEvent::Finished { .. } => {}
        }
        self.last = allocations();
    }
}

fn run(nearest: NearestKind, iterations: usize) -> (AllocationProbe, u64, usize) {
    let problem = common::oscillator_with(IntegratorKind::Exact);
    let config = PlannerConfig::paper(iterations).with_nearest(nearest);
    let planner = PaperPlanner::new(&problem, &config).unwrap();
    let mut probe = AllocationProbe::new();
    let before = allocations();
    probe.last = before;
    let result = planner.plan(5, &mut probe);
    let total = allocations() - before;
    (probe, total, result.tree.len())
}

#[test]
fn the_loop_allocates_nothing_per_iteration() {
    // Linear scan: the tree and the index are reserved up front, nothing else allocates.
    for iterations in [1000, 20_000] {
        let (probe, total, nodes) = run(NearestKind::Linear, iterations);
        eprintln!(
            "linear, {iterations} iterations: {nodes} nodes, {} improvements, {total} allocations in all",
            probe.improvements
        );
        assert!(probe.node_events > iterations / 2);
        assert_eq!(
            probe.allocating_node_events,
            vec![],
            "(iteration, allocations) of iterations that allocated"
        );
        // Setup (tree, index) plus at most 4 vectors per improvement (path, states, costs,
        // controls): independent of the iteration count.
        assert!(
            total <= 8 + 4 * probe.improvements as u64,
            "{total} allocations"
        );
    }
    // k-d tree: kiddo's stem vector starts at log2(capacity) entries and grows by doubling,
    // the only growth that cannot be reserved through kiddo's API: O(log n) events in all.
    for iterations in [1000, 20_000] {
        let (probe, total, nodes) = run(NearestKind::KdTree, iterations);
        eprintln!(
            "kd-tree, {iterations} iterations: {nodes} nodes, {} improvements, {total} allocations, \
             allocating iterations {:?}",
            probe.improvements, probe.allocating_node_events
        );
        let max_growth = (2.0 * (nodes as f64).log2()).ceil() as usize;
        assert!(
            probe.allocating_node_events.len() <= max_growth,
            "{} allocating iterations of {nodes}",
            probe.allocating_node_events.len()
        );
        assert!(probe.allocating_node_events.iter().all(|&(_, n)| n == 1));
    }
}

/// AO-RRT and SST (free and fixed horizon, best of k, goal bias, multi-step): the tree, the
/// status vectors and the k-d leaves are reserved for max_iter nodes, SST's witnesses for a
/// quarter of them (then they double). Allocations happen only at improvements (the new best
/// path) and at O(log n) growth events; pruning sweeps allocate nothing.
#[test]
fn the_new_planners_allocate_nothing_per_iteration() {
    let problem = common::oscillator_with(IntegratorKind::Exact);
    let iterations = 20_000;
    let mut multi = PlannerConfig::sst(iterations);
    multi.sst.max_steps = 4;
    let base = [
        PlannerConfig::ao_rrt(iterations),
        PlannerConfig {
            heuristic: planners::RankingHeuristic::IncumbentHorizon,
            ..PlannerConfig::ao_rrt(iterations)
        },
        PlannerConfig::sst(iterations),
        multi,
        PlannerConfig {
            goal_bias: 0.1,
            controls_per_extension: 4,
            fixed_horizon: Some(1.8),
            ..PlannerConfig::paper(iterations)
        },
    ];
    for config in base.into_iter().flat_map(|c| {
        [
            c,
            PlannerConfig {
                goal_bias: 0.1,
                controls_per_extension: 8,
                ..c
            },
            PlannerConfig {
                fixed_horizon: Some(2.0),
                goal_bias: 0.1,
                heuristic: planners::RankingHeuristic::None,
                ..c
            },
            PlannerConfig {
                goal_connection: 10,
                ..c
            },
        ]
    }) {
        let planner = Planner::new(&problem, &config).unwrap();
        let mut probe = AllocationProbe::new();
        let before = allocations();
        probe.last = before;
        let result = planner.plan(5, &mut probe);
        let nodes = result.tree.len();
        eprintln!(
            "{:?} k={} bias={} T={:?}: {nodes} nodes, {} improvements, allocating node events {:?}",
            config.algorithm,
            config.controls_per_extension,
            config.goal_bias,
            config.fixed_horizon,
            probe.improvements,
            probe.allocating_node_events
        );
        assert!(probe.node_events > 100, "{} node events", probe.node_events);
        let max_growth = (2.0 * (probe.node_events as f64).log2()).ceil() as usize;
        assert!(
            probe.allocating_node_events.len() <= max_growth,
            "{:?}: {} allocating node events",
            config,
            probe.allocating_node_events.len()
        );
        assert!(probe.allocating_node_events.iter().all(|&(_, n)| n <= 2));
    }
}
