//! `footprint::tree_bytes` is an upper bound on what a run really takes, and not a wild one (own file: the peak-tracking allocator is global to this test binary).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicI64, Ordering};

use ocp::IntegratorKind;
use planners::{
    NearestKind, NoObserver, PlannerAlgorithm, PlannerSettings, ShippedPlanner, SstParams,
    Termination, footprint,
};

struct Peak;

static LIVE: AtomicI64 = AtomicI64::new(0);
static PEAK: AtomicI64 = AtomicI64::new(0);

fn grow(by: i64) {
    let now = LIVE.fetch_add(by, Ordering::SeqCst) + by;
    PEAK.fetch_max(now, Ordering::SeqCst);
}

unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grow(layout.size() as i64);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as i64, Ordering::SeqCst);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        grow(new_size as i64 - layout.size() as i64);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Peak = Peak;

#[test]
fn the_estimate_bounds_the_measured_peak_per_node() {
    let problem = common::oscillator_with(IntegratorKind::Exact);
    let termination = Termination::iterations(50_000);
    let cases = [
        (PlannerAlgorithm::Paper, PlannerSettings::default()),
        (
            PlannerAlgorithm::Paper,
            PlannerSettings {
                nearest: NearestKind::Linear,
                ..PlannerSettings::default()
            },
        ),
        (PlannerAlgorithm::AoRrt, PlannerSettings::default()),
        (
            PlannerAlgorithm::Sst,
            PlannerSettings {
                sst: Some(SstParams {
                    max_steps: 4,
                    ..SstParams::default()
                }),
                ..PlannerSettings::default()
            },
        ),
        (
            PlannerAlgorithm::Paper,
            PlannerSettings {
                fixed_horizon: Some(2.0),
                goal_bias: 0.1,
                ..PlannerSettings::default()
            },
        ),
    ];
    let estimate = footprint::bytes_per_node::<2, 1>() as f64;
    for (algorithm, settings) in cases {
        let planner = ShippedPlanner::new(algorithm, &problem, &settings).unwrap();
        let base = LIVE.load(Ordering::SeqCst);
        PEAK.store(base, Ordering::SeqCst);
        let result = planner.plan(3, &termination, &mut NoObserver);
        let peak = (PEAK.load(Ordering::SeqCst) - base) as f64;
        let bound = footprint::node_bound(&termination) as f64 * estimate;
        eprintln!(
            "{algorithm:?} {:?}: {} nodes, peak {:.1} MB; estimate {estimate:.0} B per node, \
             {:.1} MB per run",
            settings.nearest,
            result.tree.len(),
            peak / 1e6,
            bound / 1e6
        );
        // The vectors are reserved for the iteration budget up front, so the peak follows
        // the bound on nodes, not the nodes the run kept.
        assert!(
            peak <= bound,
            "{algorithm:?}: peak {peak} above the bound {bound}"
        );
        assert!(
            bound <= 8.0 * peak,
            "{algorithm:?}: the bound {bound} is more than 8x the {peak} measured"
        );
    }
}
