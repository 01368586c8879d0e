//! Obstacles in the planners: every shipped planner of problems/oscillator_u2.toml (`paper`,
//! `ao-rrt`, `ao-rrt-ih`, `sst`, `sst-connect`, the fixed horizons) and two more tables
//! (the paper's planner with its options, SST with multi-step edges) on the oscillator with a
//! box x in [-0.1, 0.4], v in [0.3, 0.6] in the way from the start to the goal. Every tree
//! edge and every best path is re-simulated from the stored states and controls and checked
//! at the problem's checked instants by a collision checker of the test's own; the planners
//! count what they reject; an obstacle outside the state box changes nothing, bit for bit.

mod common;

use std::path::Path;

use nalgebra::{Vector1, Vector2};
use ocp::{
    AnyProblem, CollisionChecker, IntegratorKind, Obstacle, Obstacles, Oscillator, Problem, Shape,
};
use planners::{
    DynPlanner, NoObserver, PlanResult, PlannerEntry, Registry, Rejection, Stepper, Termination,
    trial_seed,
};

/// Iterations per run.
const ITERATIONS: usize = 4000;
/// Seeds per planner.
const SEEDS: u64 = 4;

/// The box of the issue, in the plane (x, v).
fn wall() -> Obstacle {
    obstacle("wall", [-0.1, 0.3], [0.4, 0.6])
}

fn obstacle(name: &str, min: [f64; 2], max: [f64; 2]) -> Obstacle {
    Obstacle {
        name: name.into(),
        axes: [0, 1],
        shape: Shape::Box { min, max },
    }
}

/// problems/oscillator_u2.toml with `obstacles` checked at 4 instants per step, and the
/// file's planner tables plus `paper-options` and `sst-multi`.
fn setup(obstacles: Vec<Obstacle>) -> (Problem<2, 1, Oscillator>, Vec<(String, toml::Table)>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator_u2.toml");
    let def = ocp::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
    let AnyProblem::Oscillator(mut p) = def.problem else {
        panic!("not an oscillator problem")
    };
    p.obstacles = Obstacles::new(obstacles, 4);
    let mut tables: Vec<(String, toml::Table)> = def.spec.planners.into_iter().collect();
    for (name, text) in [
        (
            "paper-options",
            "algorithm = \"paper\"\ngoal_bias = 0.1\ncontrols_per_extension = 4\ngoal_connection = 8",
        ),
        (
            "sst-multi",
            "algorithm = \"sst\"\ngoal_bias = 0.1\nsst = { max_steps = 4 }",
        ),
    ] {
        tables.push((name.into(), text.parse().unwrap()));
    }
    (p, tables)
}

/// Every table's planner for `problem`, by name.
fn planners(
    problem: &Problem<2, 1, Oscillator>,
    tables: &[(String, toml::Table)],
) -> Vec<(String, Box<dyn DynPlanner<2, 1>>)> {
    let any = AnyProblem::Oscillator(problem.clone());
    let registry = Registry::shipped();
    tables
        .iter()
        .map(|(name, table)| {
            let entry = PlannerEntry::parse(table, problem.max_iter()).unwrap();
            let planner = registry.build(&entry, &any).unwrap().downcast().unwrap();
            (name.clone(), planner)
        })
        .collect()
}

/// Plan all [`ITERATIONS`] (no stop at the first solution).
fn plan(planner: &dyn DynPlanner<2, 1>, seed: u64) -> PlanResult<2, 1> {
    let x0 = Vector2::zeros();
    planner.plan_dyn(
        &x0,
        seed,
        &Termination::iterations(ITERATIONS),
        &mut NoObserver,
    )
}

/// How many of the tree's edges and the best path's steps collide under `checker`, after
/// checking that each edge is one step of the problem's propagator from its parent's stored
/// state and cost under its stored control (bit for bit).
fn colliding_steps(
    problem: &Problem<2, 1, Oscillator>,
    checker: &CollisionChecker<2, 1, Oscillator>,
    r: &PlanResult<2, 1>,
    what: &str,
) -> (usize, usize) {
    let prop = problem.propagator().unwrap();
    let mut edges = 0;
    for (i, n) in r.tree.nodes().iter().enumerate().skip(1) {
        let parent = r.tree.node(n.parent().expect("not the root"));
        let (x, s) = prop.step(&parent.x, parent.cost, &n.control).unwrap();
        assert!(
            x == n.x && s.to_bits() == n.cost.to_bits(),
            "{what}: node {i} is not one step from its parent"
        );
        edges += usize::from(checker.step_collides(&parent.x, &n.control, &n.x));
    }
    let mut path = 0;
    if let Some(best) = &r.best {
        for k in 0..best.steps {
            let (x, _) = prop
                .step(&best.states[k], best.costs[k], &best.controls[k])
                .unwrap();
            assert_eq!(x, best.states[k + 1], "{what}: path step {k}");
            path += usize::from(checker.step_collides(
                &best.states[k],
                &best.controls[k],
                &best.states[k + 1],
            ));
        }
    }
    (edges, path)
}

/// Whether the table `name` sets `goal_connection`.
fn planner_connects(name: &str) -> bool {
    matches!(name, "sst-connect" | "paper-options")
}

/// Every planner over several seeds: no tree edge and no best path collides at a checked
/// instant, each planner rejects children for collisions, and most find a path around the
/// box. The same planners without the obstacle grow edges (and for some seeds best paths)
/// straight through it: the check is not vacuous.
#[test]
fn no_tree_edge_or_best_path_collides() {
    let (problem, tables) = setup(vec![wall()]);
    let checker = CollisionChecker::new(&problem, &problem.propagator().unwrap());
    let free = problem.without_obstacles();
    let free_planners = planners(&free, &tables);
    let mut free_paths_through = 0;
    for ((name, planner), (_, free_planner)) in
        planners(&problem, &tables).iter().zip(&free_planners)
    {
        let (mut rejected, mut solved, mut through, mut connected) = (0, 0, 0, 0);
        for k in 0..SEEDS {
            let seed = trial_seed(7, k);
            let what = format!("{name} seed {k}");
            let r = plan(planner.as_ref(), seed);
            assert_eq!(
                colliding_steps(&problem, &checker, &r, &what),
                (0, 0),
                "{what}: colliding (tree edges, path steps)"
            );
            if let Some(best) = &r.best {
                assert_eq!(checker.path_penetration(&best.states, &best.controls), 0.0);
                assert!(best.states.iter().all(|x| problem.is_valid(x)), "{what}");
                solved += 1;
            }
            assert!(r.rejected_collision > 0, "{what}: no child rejected");
            rejected += r.rejected_collision;
            connected += usize::from(r.history.iter().any(|h| h.connected_steps > 0));
            let f = plan(free_planner.as_ref(), seed);
            assert_eq!(f.rejected_collision, 0, "{what} without the obstacle");
            let (edges, path) = colliding_steps(&free, &checker, &f, &what);
            through += edges;
            free_paths_through += usize::from(path > 0);
        }
        eprintln!(
            "{name}: {rejected} children rejected for collisions, {solved} of {SEEDS} seeds \
             solved ({connected} by a goal connection); without the obstacle {through} tree \
             edges cross it"
        );
        if planner_connects(name) {
            assert!(
                connected > 0,
                "{name}: no goal connection among the improvements"
            );
        }
        assert!(
            through > 0,
            "{name}: the obstacle-free trees avoid the box anyway"
        );
        if !name.contains("T18") {
            assert!(
                solved >= SEEDS - 1,
                "{name}: {solved} of {SEEDS} seeds solved"
            );
        }
    }
    assert!(
        free_paths_through > 0,
        "no obstacle-free best path crosses the box"
    );
}

/// An obstacle outside the state box never collides: every planner returns the same result
/// as without obstacles, bit for bit (tree, paths, history, counters), although it takes the
/// collision branch of every step.
#[test]
fn a_far_obstacle_changes_nothing() {
    let (far, tables) = setup(vec![obstacle("far", [5.0, 5.0], [6.0, 7.0])]);
    let free = far.without_obstacles();
    for ((name, a), (_, b)) in planners(&far, &tables).iter().zip(planners(&free, &tables)) {
        let seed = trial_seed(3, 1);
        let (ra, rb) = (plan(a.as_ref(), seed), plan(b.as_ref(), seed));
        common::assert_trees_bitwise_equal(&ra.tree, &rb.tree, name);
        assert_eq!(ra.best, rb.best, "{name}");
        assert_eq!(ra.history, rb.history, "{name}");
        assert_eq!(ra.first, rb.first, "{name}");
        assert_eq!(
            (
                ra.iterations,
                ra.rejected_out_of_bounds,
                ra.rejected_integration,
                ra.pruned
            ),
            (
                rb.iterations,
                rb.rejected_out_of_bounds,
                rb.rejected_integration,
                rb.pruned
            ),
            "{name}"
        );
        assert_eq!(ra.rejected_collision, 0, "{name}");
    }
}

/// The stepper checks the instants between the knots: a step across a thin wall whose knots
/// both lie outside it is rejected at 4 checks per step (exact and rk4 steps), and passes at
/// 1; the state box is checked before the obstacles.
#[test]
fn the_stepper_checks_between_the_knots() {
    for integrator in [IntegratorKind::Exact, IntegratorKind::Rk4 { steps: 2 }] {
        for (checks, expect_hit) in [(4, true), (1, false)] {
            let (mut p, _) = setup(vec![]);
            p.integrator = integrator;
            // x(t) = 0.45 cos t + sin t: 0.4749, 0.4994, 0.5237 at the inner instants, the
            // knots at 0.45 and 0.5476.
            p.obstacles =
                Obstacles::new(vec![obstacle("thin", [0.46, -2.0], [0.535, 2.0])], checks);
            let stepper = Stepper::new(&p).unwrap();
            assert!(stepper.has_obstacles());
            let x = Vector2::new(0.45, 1.0);
            let u = Vector1::new(0.0);
            let end = stepper.propagator().step(&x, 0.0, &u).unwrap().0;
            assert!(!p.obstacles.collides(&x) && !p.obstacles.collides(&end));
            let got = stepper.step(&x, 0.0, &u);
            if expect_hit {
                assert_eq!(got, Err(Rejection::Collision), "{integrator:?}");
            } else {
                assert_eq!(got.map(|z| z.0), Ok(end), "{integrator:?}");
            }
        }
    }
    // Out of the box and into an obstacle: the box is checked first.
    let (mut p, _) = setup(vec![]);
    p.obstacles = Obstacles::new(vec![obstacle("edge", [1.9, -3.0], [3.0, 3.0])], 4);
    let stepper = Stepper::new(&p).unwrap();
    let got = stepper.step(&Vector2::new(1.99, 1.0), 0.0, &Vector1::new(2.0));
    assert_eq!(got, Err(Rejection::OutOfBounds));
    // Without obstacles the stepper is the propagator and the state box.
    let free = Stepper::new(&p.without_obstacles()).unwrap();
    assert!(!free.has_obstacles());
    let x = Vector2::new(1.95, 0.0);
    assert_eq!(
        free.step(&x, 0.0, &Vector1::new(0.0)),
        Ok(free.propagator().step(&x, 0.0, &Vector1::new(0.0)).unwrap())
    );
}
