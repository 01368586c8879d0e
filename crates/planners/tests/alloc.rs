//! No heap allocation per iteration of the planner loop (own file: the counting allocator
//! is global to this test binary).
//!
//! An observer reads this thread's allocation counter at every event, so the allocations of
//! the iterations between two events (including rejected ones) are charged to the later event.
//!
//! The executor tells the planner about a new best path (`Planner::improved`: prune, re-rank)
//! after the `SolutionImproved` event, so what that costs lands on the next node event. Such
//! an event is held to the same rule as the others (pruning may trigger an amortised index
//! rebuild, a growth event like any other) except for the incumbent-horizon ranking, whose
//! bound table grows with the best path's N (by doubling, so O(log N) times in a run) and
//! costs more than two allocations each time (`ZeroOrderHold::new`).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::Duration;

use std::path::Path;

use ocp::{AnyProblem, ExpressionProblem, IntegratorKind, Problem};
use planners::{
    NearestKind, Observer, PaperPlanner, PlannerAlgorithm, PlannerEvent, PlannerSettings,
    RankingHeuristic, ShippedPlanner, SstParams, Termination,
};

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

/// Allocations charged to node-added events (tree growth and the loop; for the first node
/// event after an improvement also the planner's `improved`) and to solution improvements
/// (building the new best path), recorded without allocating.
struct AllocationProbe {
    last: u64,
    node_events: usize,
    /// (iteration, allocations) of the node events that allocated, but the first.
    allocating_node_events: Vec<(usize, u64)>,
    /// The same for the first node event after each improvement (a subset of the above).
    allocating_after_improvement: Vec<(usize, u64)>,
    after_improvement: bool,
    improvements: usize,
}

impl AllocationProbe {
    fn new() -> Self {
        Self {
            last: 0,
            node_events: 0,
            allocating_node_events: Vec::with_capacity(10_000),
            allocating_after_improvement: Vec::with_capacity(10_000),
            after_improvement: false,
            improvements: 0,
        }
    }
}

impl<const NX: usize, const NU: usize> Observer<NX, NU> for AllocationProbe {
    fn observe(&mut self, event: &PlannerEvent<'_, NX, NU>) {
        let now = allocations();
        let delta = now - self.last;
        match event {
            PlannerEvent::NodeAdded { iteration, .. } => {
                self.node_events += 1;
                if delta > 0 && self.node_events > 1 {
                    self.allocating_node_events.push((*iteration, delta));
                    if self.after_improvement {
                        self.allocating_after_improvement.push((*iteration, delta));
                    }
                }
                self.after_improvement = false;
            }
            PlannerEvent::SolutionImproved { .. } => {
                self.improvements += 1;
                self.after_improvement = true;
            }
            PlannerEvent::Finished { .. } => {}
        }
        self.last = allocations();
    }
}

fn run(nearest: NearestKind, termination: &Termination) -> (AllocationProbe, u64, usize) {
    let problem = common::oscillator_with(IntegratorKind::Exact);
    let settings = PlannerSettings::default().with_nearest(nearest);
    let planner = PaperPlanner::new(&problem, &settings).unwrap();
    let mut probe = AllocationProbe::new();
    let before = allocations();
    probe.last = before;
    let result = planner.plan(5, termination, &mut probe);
    let total = allocations() - before;
    (probe, total, result.tree.len())
}

#[test]
fn the_loop_allocates_nothing_per_iteration() {
    // Linear scan: the tree and the index are reserved up front, nothing else allocates;
    // reading the clock for a time limit (one that does not stop the run) allocates nothing
    // either.
    for (iterations, time_limit) in [(1000, None), (20_000, None), (20_000, Some(3600))] {
        let mut termination = Termination::iterations(iterations);
        if let Some(s) = time_limit {
            termination = termination.with_time_limit(Duration::from_secs(s));
        }
        let (probe, total, nodes) = run(NearestKind::Linear, &termination);
        eprintln!(
            "linear, {iterations} iterations, time limit {time_limit:?} s: {nodes} nodes, {} \
             improvements, {total} allocations in all",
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
        let (probe, total, nodes) = run(NearestKind::KdTree, &Termination::iterations(iterations));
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
    let termination = Termination::iterations(20_000);
    let multi = PlannerSettings {
        sst: Some(SstParams {
            max_steps: 4,
            ..SstParams::default()
        }),
        ..PlannerSettings::default()
    };
    let base = [
        (PlannerAlgorithm::AoRrt, PlannerSettings::default()),
        (
            PlannerAlgorithm::AoRrt,
            PlannerSettings {
                heuristic: RankingHeuristic::IncumbentHorizon,
                ..PlannerSettings::default()
            },
        ),
        (PlannerAlgorithm::Sst, PlannerSettings::default()),
        (PlannerAlgorithm::Sst, multi),
        (
            PlannerAlgorithm::Paper,
            PlannerSettings {
                goal_bias: 0.1,
                controls_per_extension: 4,
                fixed_horizon: Some(1.8),
                ..PlannerSettings::default()
            },
        ),
    ];
    for (algorithm, settings) in base.into_iter().flat_map(|(a, s)| {
        [
            (a, s),
            (
                a,
                PlannerSettings {
                    goal_bias: 0.1,
                    controls_per_extension: 8,
                    ..s
                },
            ),
            (
                a,
                PlannerSettings {
                    fixed_horizon: Some(2.0),
                    goal_bias: 0.1,
                    heuristic: RankingHeuristic::None,
                    ..s
                },
            ),
            (
                a,
                PlannerSettings {
                    goal_connection: Some(10),
                    ..s
                },
            ),
        ]
    }) {
        let planner = ShippedPlanner::new(algorithm, &problem, &settings).unwrap();
        let mut probe = AllocationProbe::new();
        let before = allocations();
        probe.last = before;
        let result = planner.plan(5, &termination, &mut probe);
        let nodes = result.tree.len();
        eprintln!(
            "{algorithm:?} k={} bias={} T={:?} connection={:?} heuristic={:?}: {nodes} nodes, {} \
             improvements, allocating node events {:?}, after improvements {:?}",
            settings.controls_per_extension,
            settings.goal_bias,
            settings.fixed_horizon,
            settings.goal_connection,
            settings.heuristic,
            probe.improvements,
            probe.allocating_node_events,
            probe.allocating_after_improvement
        );
        assert!(probe.node_events > 100, "{} node events", probe.node_events);
        // The incumbent-horizon ranking's bound table grows after some improvements; those
        // events are bounded apart (the table doubles: at most log2(N) + 1 times for a best
        // path of N <= nodes steps). Every other allocating event is a growth event.
        let ih = settings.heuristic == RankingHeuristic::IncumbentHorizon;
        let is_table =
            |e: &(usize, u64)| ih && e.1 > 2 && probe.allocating_after_improvement.contains(e);
        let (tables, growth): (Vec<_>, Vec<_>) = probe
            .allocating_node_events
            .iter()
            .partition(|e| is_table(e));
        let max_tables = (probe.node_events as f64).log2().ceil() as usize + 1;
        assert!(
            tables.len() <= max_tables,
            "{algorithm:?} {settings:?}: {} table growths: {tables:?}",
            tables.len()
        );
        let max_growth = (2.0 * (probe.node_events as f64).log2()).ceil() as usize;
        assert!(
            growth.len() <= max_growth,
            "{algorithm:?} {settings:?}: {} allocating node events",
            growth.len()
        );
        assert!(
            growth.iter().all(|&(_, n)| n <= 2),
            "{algorithm:?} {settings:?}: (iteration, allocations) {growth:?}"
        );
    }
}

/// `problems/FILE`, with its `[system]` table replaced by `system` when given.
fn expression_problem(file: &str, system: Option<&str>) -> AnyProblem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems")
        .join(file);
    let mut text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
    if let Some(system) = system {
        let start = text.find("[system]").expect("a [system] table");
        let end = start
            + text[start..]
                .find("\n[problem]")
                .expect("a [problem] table");
        text = format!("{}{system}{}", &text[..start], &text[end..]);
    }
    let def = ocp::parse_problem(&path, &text).unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(def.problem, AnyProblem::Expression(_)), "{file}");
    def.problem
}

/// Runs every shipped algorithm (and the `extra` configurations) on `problem` for
/// `iterations` and checks that only growth events allocate (at most two allocations each,
/// O(log n) of them) and that the paper's planner with the linear scan (everything reserved
/// up front) allocates at no node event.
fn assert_no_allocation_per_iteration<const NX: usize, const NU: usize, S>(
    label: &str,
    problem: &Problem<NX, NU, S>,
    iterations: usize,
    extra: &[(PlannerAlgorithm, PlannerSettings)],
) where
    S: ocp::System<NX, NU>,
{
    let termination = Termination::iterations(iterations);
    let configs = [
        (
            PlannerAlgorithm::Paper,
            PlannerSettings::default().with_nearest(NearestKind::Linear),
        ),
        (PlannerAlgorithm::Paper, PlannerSettings::default()),
        (
            PlannerAlgorithm::AoRrt,
            PlannerSettings {
                controls_per_extension: 4,
                goal_bias: 0.1,
                ..PlannerSettings::default()
            },
        ),
        (
            PlannerAlgorithm::Sst,
            PlannerSettings {
                controls_per_extension: 4,
                goal_bias: 0.1,
                ..PlannerSettings::default()
            },
        ),
    ];
    for (algorithm, settings) in configs.into_iter().chain(extra.iter().copied()) {
        let planner = ShippedPlanner::new(algorithm, problem, &settings).unwrap();
        let mut probe = AllocationProbe::new();
        probe.last = allocations();
        let result = planner.plan(5, &termination, &mut probe);
        let nodes = result.tree.len();
        eprintln!(
            "{label}, {algorithm:?} {:?} k={}: {nodes} nodes, {} node events, {} improvements, \
             allocating node events {:?}",
            settings.nearest,
            settings.controls_per_extension,
            probe.node_events,
            probe.improvements,
            probe.allocating_node_events
        );
        assert!(
            probe.node_events > 100,
            "{label} {algorithm:?}: {} node events",
            probe.node_events
        );
        if algorithm == PlannerAlgorithm::Paper && settings.nearest == NearestKind::Linear {
            assert_eq!(
                probe.allocating_node_events,
                vec![],
                "{label}: (iteration, allocations) of iterations that allocated"
            );
        }
        let max_growth = (2.0 * (probe.node_events as f64).log2()).ceil() as usize;
        assert!(
            probe.allocating_node_events.len() <= max_growth,
            "{label} {algorithm:?}: {} allocating node events of {}",
            probe.allocating_node_events.len(),
            probe.node_events
        );
        assert!(
            probe.allocating_node_events.iter().all(|&(_, n)| n <= 2),
            "{label} {algorithm:?}: (iteration, allocations) {:?}",
            probe.allocating_node_events
        );
    }
}

/// Expression systems (`kind = "expression"`): the nonlinear dynamics are evaluated by the
/// postfix tape on a fixed-size stack, so a plan allocates nothing per iteration, as on a
/// built-in system: the pendulum written as an expression (rk4, 2 states) and the planar
/// quadrotor of problems/planar_quadrotor.toml (6 states, 2 controls, rk4 with 2 sub-steps).
#[test]
fn expression_systems_allocate_nothing_per_iteration() {
    let pendulum = expression_problem(
        "pendulum.toml",
        Some(
            "[system]\nkind = \"expression\"\nstates = [\"theta\", \"omega\"]\n\
             controls = [\"u\"]\nparameters = { g = 9.81, l = 1.0, b = 0.1 }\n\
             dynamics = [\"omega\", \"-g / l * sin(theta) - b * omega + u\"]\n",
        ),
    );
    let AnyProblem::Expression(ExpressionProblem::X2U1(pendulum)) = pendulum else {
        panic!("the expression pendulum has 2 states and 1 control")
    };
    assert!(
        ocp::System::linear_form(&pendulum.system).is_none(),
        "the pendulum is nonlinear"
    );
    assert_eq!(pendulum.integrator, IntegratorKind::Rk4 { steps: 1 });
    assert_no_allocation_per_iteration("expression pendulum", &pendulum, 20_000, &[]);

    let AnyProblem::Expression(ExpressionProblem::X6U2(quadrotor)) =
        expression_problem("planar_quadrotor.toml", None)
    else {
        panic!("planar_quadrotor.toml has 6 states and 2 controls")
    };
    assert!(
        ocp::System::linear_form(&quadrotor.system).is_none(),
        "the quadrotor is nonlinear"
    );
    assert_no_allocation_per_iteration("planar quadrotor", &quadrotor, 5_000, &[]);
}

/// Obstacles: the collision check of every step (the exact states between the knots, or rk4
/// sub-steps) allocates nothing. The oscillator with a box in the way and three more away
/// from it, checked at 4 instants per step: every shipped algorithm, SST with multi-step
/// edges and with the goal connection, the paper's planner with its options.
#[test]
fn obstacles_allocate_nothing_per_iteration() {
    let boxed = |min: [f64; 2], max: [f64; 2]| ocp::Obstacle {
        name: "box".into(),
        axes: [0, 1],
        shape: ocp::Shape::Box { min, max },
    };
    let obstacles = ocp::Obstacles::new(
        vec![
            boxed([-0.1, 0.3], [0.4, 0.6]),
            boxed([1.2, -1.5], [1.6, -0.5]),
            boxed([-1.5, 1.0], [-1.0, 1.5]),
            boxed([-1.8, -1.8], [-1.2, -1.2]),
        ],
        4,
    );
    let extra = [
        (
            PlannerAlgorithm::Sst,
            PlannerSettings {
                goal_bias: 0.1,
                sst: Some(SstParams {
                    max_steps: 4,
                    ..SstParams::default()
                }),
                ..PlannerSettings::default()
            },
        ),
        (
            PlannerAlgorithm::Sst,
            PlannerSettings {
                goal_connection: Some(8),
                ..PlannerSettings::default()
            },
        ),
        (
            PlannerAlgorithm::Paper,
            PlannerSettings {
                goal_bias: 0.1,
                controls_per_extension: 4,
                goal_connection: Some(8),
                ..PlannerSettings::default()
            },
        ),
    ];
    for integrator in [IntegratorKind::Exact, IntegratorKind::Rk4 { steps: 1 }] {
        let problem = Problem {
            obstacles: obstacles.clone(),
            ..common::oscillator_with(integrator)
        };
        let label = format!("oscillator with obstacles, {integrator:?}");
        let extra: &[_] = if integrator == IntegratorKind::Exact {
            &extra
        } else {
            &[]
        };
        assert_no_allocation_per_iteration(&label, &problem, 20_000, extra);
    }
}

/// The kinodynamic planners (`krrt-star` with k-nearest and with radius near sets,
/// `kfmt-star`), on the paper's energy-only oscillator (steering at rho = 1, edges of at most
/// 6 steps, so the root cannot reach the ball in one edge) and among the wall of
/// problems/oscillator_obstacle.toml: vertices, the k-d index, the near-set, candidate and
/// heap buffers are reserved up front; only growth events (the run's tree and the k-d index
/// doubling, at most two allocations each, O(log n) of them) and improvements (the new best
/// path) allocate. The first node event, after kfmt-star's batch is drawn and indexed, is
/// set-up.
#[test]
fn the_kinodynamic_planners_allocate_nothing_per_iteration() {
    use planners::{NearRule, SteeringParams};
    let energy = common::oscillator_with(IntegratorKind::Exact);
    assert_eq!(energy.cost.time_weight(), 0.0);
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator_obstacle.toml");
    let AnyProblem::Oscillator(walled) = ocp::load_problem(&path).unwrap().problem else {
        panic!("oscillator_obstacle.toml is an oscillator problem")
    };
    assert!(!walled.obstacles.is_empty());
    let steering = |k: f64, radius: Option<f64>, samples: Option<u32>| {
        Some(SteeringParams {
            k,
            radius,
            samples,
            ..SteeringParams::default()
        })
    };
    // The energy-only cost needs the steering's time weight.
    let energy_only = |s: PlannerSettings| PlannerSettings {
        steering: s.steering.map(|p| SteeringParams {
            time_weight: Some(1.0),
            max_steps: 6,
            ..p
        }),
        ..s
    };
    let configs = [
        (
            PlannerAlgorithm::KrrtStar,
            PlannerSettings {
                goal_bias: 0.05,
                steering: steering(10.0, None, None),
                ..PlannerSettings::default()
            },
            20_000,
        ),
        (
            PlannerAlgorithm::KrrtStar,
            PlannerSettings {
                steering: steering(6.0, Some(3.0), None),
                ..PlannerSettings::default()
            },
            20_000,
        ),
        (
            PlannerAlgorithm::KfmtStar,
            PlannerSettings {
                steering: steering(10.0, None, Some(2000)),
                ..PlannerSettings::default()
            },
            5_000,
        ),
        // Cost-to-go near sets with path-biased samples, and batches of kfmt-star.
        (
            PlannerAlgorithm::KrrtStar,
            PlannerSettings {
                steering: steering(10.0, None, None).map(|p| SteeringParams {
                    near: NearRule::CostToGo,
                    path_bias: Some(0.3),
                    ..p
                }),
                ..PlannerSettings::default()
            },
            5_000,
        ),
        (
            PlannerAlgorithm::KfmtStar,
            PlannerSettings {
                steering: steering(5.0, None, Some(500)).map(|p| SteeringParams {
                    near: NearRule::CostToGo,
                    path_bias: Some(0.5),
                    batches: Some(3),
                    ..p
                }),
                ..PlannerSettings::default()
            },
            5_000,
        ),
    ];
    for (label, problem) in [("energy", &energy), ("wall", &walled)] {
        for (algorithm, settings, iterations) in &configs {
            let settings = if label == "energy" {
                &energy_only(*settings)
            } else {
                settings
            };
            let planner = ShippedPlanner::new(*algorithm, problem, settings).unwrap();
            let mut probe = AllocationProbe::new();
            probe.last = allocations();
            let result = planner.plan(5, &Termination::iterations(*iterations), &mut probe);
            eprintln!(
                "{label}, {algorithm:?} {:?}: {} nodes, {} node events, {} improvements, \
                 allocating node events {:?}",
                settings.steering.unwrap(),
                result.tree.len(),
                probe.node_events,
                probe.improvements,
                probe.allocating_node_events
            );
            assert!(result.solved(), "{label} {algorithm:?}");
            assert!(
                probe.node_events > 200,
                "{label} {algorithm:?}: {} node events",
                probe.node_events
            );
            let max_growth = (2.0 * (probe.node_events as f64).log2()).ceil() as usize;
            assert!(
                probe.allocating_node_events.len() <= max_growth,
                "{label} {algorithm:?}: {} allocating node events of {}",
                probe.allocating_node_events.len(),
                probe.node_events
            );
            assert!(
                probe.allocating_node_events.iter().all(|&(_, n)| n <= 2),
                "{label} {algorithm:?}: (iteration, allocations) {:?}",
                probe.allocating_node_events
            );
        }
    }
}
