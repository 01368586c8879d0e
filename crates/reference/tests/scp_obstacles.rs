//! SCP among obstacles: on a linear system it agrees with the convex restriction of the
//! same class (another solver: one Clarabel solve); on the nonlinear unicycle it clears a
//! box that plain SCP from the same warm start cuts through, at every checked instant, with
//! controls that re-simulate to its states.

mod common;

use common::paper_problem;
use nalgebra::{SVector, Vector2, Vector3};
use ocp::obstacles::{Obstacle, Obstacles, Shape};
use ocp::{BoxBounds, IntegratorKind, Oscillator, Problem, RunningCost, Unicycle};
use reference::{
    GlobalSettings, ObstacleScpOptions, ScpOptions, Terminal, WarmStart, face_assignment,
    global_optimum, restricted_optimum, solve_scp, solve_scp_among_obstacles,
};

fn boxed(min: [f64; 2], max: [f64; 2]) -> Obstacle {
    Obstacle {
        name: "box".into(),
        axes: [0, 1],
        shape: Shape::Box { min, max },
    }
}

fn scene(min: [f64; 2], max: [f64; 2]) -> Problem<2, 1, Oscillator> {
    Problem {
        obstacles: Obstacles::new(vec![boxed(min, max)], 4),
        ..paper_problem()
    }
}

/// Whether every checked instant of `controls` from x0 is free (the problem's integrator).
fn free<const NX: usize, const NU: usize, S: ocp::System<NX, NU>>(
    p: &Problem<NX, NU, S>,
    controls: &[SVector<f64, NU>],
) -> bool {
    let prop = p.propagator().unwrap();
    let roll: Vec<_> = prop
        .rollout(&p.x0, controls)
        .unwrap()
        .into_iter()
        .map(|(x, _)| x)
        .collect();
    let checker = p.collision_checker(&prop);
    (0..controls.len()).all(|k| !checker.step_collides(&roll[k], &controls[k], &roll[k + 1]))
}

#[test]
fn on_a_linear_system_it_reaches_the_restriction_of_the_warm_starts_class() {
    let p = scene([-0.1, 0.3], [0.4, 0.6]);
    let ball = Terminal::goal_ball(p.goal_tol);
    // A collision-free warm start that is not optimal: the optimum round a grown box.
    let grown = scene([-0.2, 0.2], [0.5, 0.7]);
    let warm = global_optimum(&grown, 18, ball, None, &GlobalSettings::default()).unwrap();
    assert!(free(&p, &warm.controls));
    let class = face_assignment(&p, &warm.states, &warm.controls).unwrap();
    let restricted = restricted_optimum(&p, 18, ball, &class).unwrap();
    let j_restricted = restricted.cost.unwrap();
    let options = ObstacleScpOptions {
        reach: f64::INFINITY,
        margin: 1e-8,
        ..Default::default()
    };
    let sol = solve_scp_among_obstacles(
        &p,
        18,
        ball,
        &warm.controls,
        &ScpOptions::default(),
        &options,
    )
    .unwrap();
    assert!(sol.best_known && sol.collision_free && sol.consistent);
    assert_eq!(sol.faces, class);
    assert_eq!(sol.rows, 18 * 4);
    let j = sol.cost.unwrap();
    assert!(
        (j - j_restricted).abs() <= 1e-6 * j_restricted,
        "SCP {j} against the restriction {j_restricted}"
    );
    assert!(j < warm.cost.unwrap() * (1.0 - 1e-3), "{j} {:?}", warm.cost);
    assert!(free(&p, &sol.scp.controls));
    // The default reach (pairs near the warm start, the rest added on collision) finds a
    // path at least as cheap, and never below the certified optimum.
    let near = solve_scp_among_obstacles(
        &p,
        18,
        ball,
        &warm.controls,
        &ScpOptions::default(),
        &ObstacleScpOptions {
            margin: 1e-8,
            ..Default::default()
        },
    )
    .unwrap();
    let global = global_optimum(&p, 18, ball, None, &GlobalSettings::default()).unwrap();
    let jn = near.cost.unwrap();
    assert!(near.rows < sol.rows, "{} rows", near.rows);
    assert!(jn <= j * (1.0 + 1e-9), "{jn} {j}");
    assert!(
        jn >= global.lower_bound * (1.0 - 1e-7),
        "{jn} {}",
        global.lower_bound
    );
}

/// The unicycle from (0, 0, 0) to (2, 0, 0) with a box across the straight line.
fn unicycle_scene() -> Problem<3, 2, Unicycle> {
    Problem {
        system: Unicycle,
        cost: RunningCost::control_energy(),
        x0: Vector3::zeros(),
        goal: Vector3::new(2.0, 0.0, 0.0),
        goal_tol: 0.1,
        state_box: BoxBounds::new(Vector3::new(-1.0, -2.0, -4.0), Vector3::new(3.0, 2.0, 4.0)),
        control_box: BoxBounds::new(Vector2::new(-1.0, -1.0), Vector2::new(1.0, 1.0)),
        dt: 0.1,
        t_max: 100.0,
        integrator: IntegratorKind::Rk4 { steps: 1 },
        obstacles: Obstacles::new(vec![boxed([0.8, -0.5], [1.2, 0.25])], 4),
    }
}

#[test]
fn on_the_unicycle_it_clears_the_box_that_plain_scp_cuts_through() {
    let p = unicycle_scene();
    let ball = Terminal::goal_ball(p.goal_tol);
    // Over the top of the box: left, straight, right, straight, left, at 0.5 m/s.
    let turns = [(10, 1.0), (10, 0.0), (20, -1.0), (10, 0.0), (10, 1.0)];
    let warm: Vec<SVector<f64, 2>> = turns
        .iter()
        .flat_map(|&(n, w)| std::iter::repeat_n(Vector2::new(0.5, w), n))
        .collect();
    let n = warm.len();
    assert!(free(&p, &warm), "the warm start must clear the box");
    let plain = solve_scp(
        &p.without_obstacles(),
        n,
        ball,
        &WarmStart::Controls(warm.clone()),
        &ScpOptions::default(),
    )
    .unwrap();
    assert!(plain.feasible);
    assert!(
        !free(&p, &plain.controls),
        "plain SCP should cut through the box"
    );
    let sol = solve_scp_among_obstacles(
        &p,
        n,
        ball,
        &warm,
        &ScpOptions::default(),
        &ObstacleScpOptions::default(),
    )
    .unwrap();
    assert!(sol.best_known, "{:?}", sol.scp.status);
    assert!(sol.collision_free && sol.consistent && sol.scp.feasible);
    assert!(free(&p, &sol.scp.controls));
    let j = sol.cost.unwrap();
    // Dearer than the obstacle-free local optimum, cheaper than the warm start's controls.
    assert!(j > plain.cost * 1.01, "{j} {}", plain.cost);
    assert!(j < sol.warm_start_cost, "{j} {}", sol.warm_start_cost);
    // It goes over the box: above its top wherever it is above the box's span in x.
    for x in &sol.scp.states {
        if x[0] > 0.8 && x[0] < 1.2 {
            assert!(x[1] >= 0.25, "{x}");
        }
    }
    assert!(sol.dense_penetration < 0.01, "{}", sol.dense_penetration);
    // A warm start of the wrong length is refused.
    assert!(
        solve_scp_among_obstacles(
            &p,
            n + 1,
            ball,
            &warm,
            &ScpOptions::default(),
            &ObstacleScpOptions::default()
        )
        .is_err()
    );
}
