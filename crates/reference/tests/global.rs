//! The certified global optimum among obstacles: brute force over every face assignment,
//! invariance to a far obstacle, a blocking obstacle raising the optimum, collision checks of
//! the incumbent (at the checked instants and densely), a proven infeasible case, a disc.

mod common;

use common::{oscillator, paper_problem};
use nalgebra::{SVector, Vector1, Vector2};
use ocp::obstacles::{Obstacle, Obstacles, Shape};
use ocp::{BoxBounds, IntegratorKind, Oscillator, Pendulum, Problem};
use reference::{
    FaceAssignment, GlobalSettings, GlobalStatus, HeldFace, QpOptions, Terminal, face_assignment,
    global_best_horizon, global_best_horizon_given, global_optimum, restricted_optimum, solve_qp,
};

fn boxed(min: [f64; 2], max: [f64; 2]) -> Obstacle {
    Obstacle {
        name: "box".into(),
        axes: [0, 1],
        shape: Shape::Box { min, max },
    }
}

fn with_obstacles(
    p: &Problem<2, 1, Oscillator>,
    list: Vec<Obstacle>,
    m: u32,
) -> Problem<2, 1, Oscillator> {
    Problem {
        obstacles: Obstacles::new(list, m),
        ..p.clone()
    }
}

/// The paper's oscillator with the box x in [-0.1, 0.4], v in [0.3, 0.6], m checks per step.
fn paper_scene(m: u32) -> Problem<2, 1, Oscillator> {
    with_obstacles(&paper_problem(), vec![boxed([-0.1, 0.3], [0.4, 0.6])], m)
}

/// The paper's scene (the box x in [-0.1, 0.4], v in [0.3, 0.6], 4 checks per step, energy
/// cost): every horizon closes to the certified gap, at the optima measured when the scene was
/// chosen, and at N = 40 the obstacle-free optimum already clears the box.
#[test]
fn the_paper_scene_closes_at_every_horizon() {
    let p = paper_scene(4);
    let ball = Terminal::goal_ball(p.goal_tol);
    for (n, expected) in [
        (14, 4.274167),
        (18, 1.734049),
        (25, 0.840202),
        (40, 0.383405),
    ] {
        let free = solve_qp(&p.without_obstacles(), n, ball, QpOptions::default()).unwrap();
        let sol = global_optimum(&p, n, ball, None, &GlobalSettings::default()).unwrap();
        assert_eq!(sol.status, GlobalStatus::Optimal, "N = {n}");
        let cost = sol.cost.unwrap();
        assert!(
            (cost - expected).abs() <= 1e-5 * expected,
            "N = {n}: {cost}"
        );
        assert!(sol.lower_bound <= cost && (cost - sol.lower_bound) <= 1e-6 * cost);
        assert!(cost >= free.cost.unwrap() * (1.0 - 1e-7), "N = {n}");
    }
}

/// Every face assignment of a tiny case, each restricted QP solved: the least is the
/// optimum.
fn brute_force(p: &Problem<2, 1, Oscillator>, n: usize, terminal: Terminal) -> Option<f64> {
    let m = p.obstacles.checks_per_step() as usize;
    let pairs = n * m * p.obstacles.len();
    let mut best: Option<f64> = None;
    for code in 0..4usize.pow(pairs as u32) {
        let faces = FaceAssignment {
            n_steps: n,
            checks_per_step: m,
            n_obstacles: p.obstacles.len(),
            faces: (0..pairs)
                .map(|i| HeldFace::Face {
                    index: (code >> (2 * i)) & 3,
                })
                .collect(),
        };
        let sol = restricted_optimum(p, n, terminal, &faces).unwrap();
        if let Some(c) = sol.cost {
            best = Some(best.map_or(c, |b: f64| b.min(c)));
        }
    }
    best
}

/// The relative difference |a - b| / |b|.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Re-simulate `controls` with ocp's exact integrator and check every step with the
/// problem's collision checker; also the dense re-check (16 m instants per step).
fn collision_checks(p: &Problem<2, 1, Oscillator>, controls: &[SVector<f64, 1>]) -> (bool, f64) {
    let exact = p.propagator_with(IntegratorKind::Exact).unwrap();
    let roll: Vec<_> = exact
        .rollout(&p.x0, controls)
        .unwrap()
        .into_iter()
        .map(|(x, _)| x)
        .collect();
    let checker = p.collision_checker(&exact);
    let free =
        (0..controls.len()).all(|k| !checker.step_collides(&roll[k], &controls[k], &roll[k + 1]));
    let dense = ocp::CollisionChecker::with_checks(
        p,
        &exact,
        ocp::obstacles::DENSE_RECHECK_FACTOR * p.obstacles.checks_per_step(),
    );
    (free, dense.path_penetration(&roll, controls))
}

/// The longest path length in the plane of the (first) obstacle between consecutive checked
/// instants, summed over 16 sub-intervals each.
fn longest_arc(p: &Problem<2, 1, Oscillator>, controls: &[SVector<f64, 1>]) -> f64 {
    let exact = p.propagator_with(IntegratorKind::Exact).unwrap();
    let roll = exact.rollout(&p.x0, controls).unwrap();
    let m = p.obstacles.checks_per_step();
    let dense = ocp::CollisionChecker::with_checks(p, &exact, 16 * m);
    let o = &p.obstacles.as_slice()[0];
    let mut longest: f64 = 0.0;
    for (k, u) in controls.iter().enumerate() {
        let mut pts = vec![roll[k].0];
        dense.for_each_between(&roll[k].0, u, |x| {
            pts.push(*x.unwrap());
            true
        });
        pts.push(roll[k + 1].0);
        for chunk in pts.windows(2).collect::<Vec<_>>().chunks(16) {
            let arc: f64 = chunk
                .iter()
                .map(|w| {
                    let (a, b) = (o.project(&w[0]), o.project(&w[1]));
                    (a[0] - b[0]).hypot(a[1] - b[1])
                })
                .sum();
            longest = longest.max(arc);
        }
    }
    longest
}

#[test]
fn brute_force_over_every_face_assignment_equals_the_branch_and_bound() {
    // dt = 0.3 so that a few steps cross the plane: 4^6 (N = 6, m = 1), 4^5 (N = 5, m = 1)
    // and 4^6 (N = 3, m = 2) restricted QPs, each box centred near the free optimum's middle
    // knot so that detours on several sides compete.
    let base = oscillator(1.0, [0.0, 0.0], [1.0, 1.0], 3.0, 0.3);
    let cases = [
        (6, 1, Terminal::Exact, boxed([-0.07, 0.28], [0.48, 0.73])),
        (
            5,
            1,
            Terminal::goal_ball(0.1),
            boxed([0.08, 0.5], [0.63, 0.95]),
        ),
        (
            3,
            2,
            Terminal::goal_ball(0.1),
            boxed([0.2, 1.3], [0.76, 1.74]),
        ),
    ];
    for (n, m, terminal, obstacle) in cases {
        let p = with_obstacles(&base, vec![obstacle], m);
        let free = solve_qp(&base, n, terminal, QpOptions::default())
            .unwrap()
            .cost
            .unwrap();
        let brute = brute_force(&p, n, terminal);
        let sol = global_optimum(&p, n, terminal, None, &GlobalSettings::default()).unwrap();
        match brute {
            Some(best) => {
                assert!(
                    best > 1.1 * free,
                    "N = {n}: the box must matter ({best} vs {free})"
                );
                assert_eq!(sol.status, GlobalStatus::Optimal, "N = {n}");
                let cost = sol.cost.unwrap();
                assert!(
                    rel(cost, best) < 1e-6,
                    "N = {n}: B&B {cost} vs brute force {best}"
                );
                assert!(sol.lower_bound <= cost);
                assert!(
                    sol.lower_bound <= best,
                    "the bound {} > {best}",
                    sol.lower_bound
                );
                assert!(sol.gap().unwrap() <= 1e-6);
                assert!(collision_checks(&p, &sol.controls).0);
            }
            None => {
                assert_eq!(sol.status, GlobalStatus::Infeasible, "N = {n}");
                assert!(sol.cost.is_none() && sol.lower_bound == f64::INFINITY);
            }
        }
    }
}

#[test]
fn a_far_obstacle_changes_nothing() {
    let base = paper_problem();
    // Outside the state box [-2, 2]^2: no admissible knot comes near it.
    let p = with_obstacles(&base, vec![boxed([2.5, -1.0], [3.0, 1.0])], 4);
    for terminal in [Terminal::Exact, Terminal::goal_ball(base.goal_tol)] {
        for n in [10, 18, 30] {
            let qp = solve_qp(&base, n, terminal, QpOptions::default()).unwrap();
            let sol = global_optimum(&p, n, terminal, None, &GlobalSettings::default()).unwrap();
            assert_eq!(sol.status, GlobalStatus::Optimal);
            assert_eq!(
                sol.nodes, 1,
                "the root relaxation is already collision-free"
            );
            let (c, q) = (sol.cost.unwrap(), qp.cost.unwrap());
            // Two interior-point solves (sparse here, condensed there) at tolerance 1e-9.
            assert!(rel(c, q) < 1e-9, "N = {n}: {c} vs the plain QP {q}");
            assert!(sol.lower_bound <= c && sol.gap().unwrap() < 1e-8);
            for (a, b) in sol.controls.iter().zip(&qp.controls) {
                assert!((a - b).amax() < 1e-5);
            }
        }
    }
}

#[test]
fn an_obstacle_across_the_free_optimum_raises_it() {
    let p = paper_scene(4);
    let ball = Terminal::goal_ball(p.goal_tol);
    let free = solve_qp(&p.without_obstacles(), 18, ball, QpOptions::default()).unwrap();
    assert!(
        !collision_checks(&p, &free.controls).0,
        "the free optimum crosses the box"
    );
    let sol = global_optimum(&p, 18, ball, None, &GlobalSettings::default()).unwrap();
    assert_eq!(sol.status, GlobalStatus::Optimal);
    // Measured: 0.6394 without the box, 1.7340 with it.
    assert!(
        sol.lower_bound > 2.0 * free.cost.unwrap(),
        "{}",
        sol.lower_bound
    );
    assert!(rel(sol.cost.unwrap(), 1.734049) < 1e-6, "{:?}", sol.cost);
}

#[test]
fn the_incumbent_clears_every_checked_instant_and_the_dense_recheck_is_small() {
    let p = paper_scene(4);
    let ball = Terminal::goal_ball(p.goal_tol);
    for n in [14, 18, 25] {
        let sol = global_optimum(&p, n, ball, None, &GlobalSettings::default()).unwrap();
        assert_eq!(sol.status, GlobalStatus::Optimal, "N = {n}");
        let (free, dense) = collision_checks(&p, &sol.controls);
        assert!(free, "N = {n}: a checked instant collides");
        // Between two checked instants whose states are both outside, a state lies at most
        // half the arc between them from one of them, so at most that deep: the bound is half
        // the longest arc (in the obstacle's plane) between consecutive checked instants.
        let arc = longest_arc(&p, &sol.controls);
        println!(
            "N = {n}: dense penetration {dense:.3e}, half the longest arc {:.3e}",
            arc / 2.0
        );
        assert!(
            dense > 0.0 && dense <= 0.5 * arc,
            "N = {n}: {dense} > {arc} / 2"
        );
        // The states are the exact re-simulation of the controls.
        let exact = p.propagator_with(IntegratorKind::Exact).unwrap();
        let roll = exact.rollout(&p.x0, &sol.controls).unwrap();
        for (x, (y, _)) in sol.states.iter().zip(&roll) {
            assert!((x - y).amax() < 1e-12);
        }
        assert!((sol.states[n] - p.goal).norm() <= p.goal_tol + 1e-8);
        assert!(sol.controls.iter().all(|u| u[0].abs() <= 3.0 + 1e-8));
    }
}

#[test]
fn a_box_around_the_goal_is_proven_infeasible() {
    let base = paper_problem();
    // The goal ball (radius 0.1 about (1, 1)) lies inside the open box: x_N cannot be in both.
    let p = with_obstacles(&base, vec![boxed([0.85, 0.85], [1.15, 1.15])], 4);
    for terminal in [Terminal::Exact, Terminal::goal_ball(base.goal_tol)] {
        let sol = global_optimum(&p, 18, terminal, None, &GlobalSettings::default()).unwrap();
        assert_eq!(sol.status, GlobalStatus::Infeasible);
        assert_eq!(sol.cost, None);
        assert_eq!(sol.lower_bound, f64::INFINITY);
        assert!(sol.controls.is_empty() && sol.faces.is_empty());
    }
    // A wall across the plane at x in (0.5, 0.6), beyond the state box in v, with instants
    // dt / 4 apart: the path cannot step over it (|v| <= ~2.6 moves x by <= 0.07 < 0.1).
    let wall = with_obstacles(&base, vec![boxed([0.5, -3.0], [0.6, 3.0])], 4);
    let sol = global_optimum(
        &wall,
        18,
        Terminal::goal_ball(0.1),
        None,
        &GlobalSettings::default(),
    )
    .unwrap();
    println!("wall: {:?} after {} nodes", sol.status, sol.nodes);
    assert_eq!(sol.status, GlobalStatus::Infeasible);
}

#[test]
fn a_disc_is_cleared_and_its_optimum_bracketed() {
    let disc = Obstacle {
        name: "disc".into(),
        axes: [0, 1],
        shape: Shape::Disc {
            center: [0.15, 0.45],
            radius: 0.15,
        },
    };
    let p = with_obstacles(&paper_problem(), vec![disc.clone()], 4);
    let ball = Terminal::goal_ball(p.goal_tol);
    let free = solve_qp(&p.without_obstacles(), 18, ball, QpOptions::default()).unwrap();
    assert!(
        !collision_checks(&p, &free.controls).0,
        "the free optimum crosses the disc"
    );
    let settings = GlobalSettings {
        time_limit: 20.0,
        ..GlobalSettings::default()
    };
    let sol = global_optimum(&p, 18, ball, None, &settings).unwrap();
    let cost = sol.cost.expect("a tangent restriction clears the disc");
    println!(
        "disc: {:?} lower {} cost {cost} gap {:?} nodes {} time {:.2}",
        sol.status,
        sol.lower_bound,
        sol.gap(),
        sol.nodes,
        sol.solve_time
    );
    assert!(sol.lower_bound <= cost);
    assert!(
        sol.lower_bound > 1.2 * free.cost.unwrap(),
        "the disc raises the bound"
    );
    let (clear, _) = collision_checks(&p, &sol.controls);
    assert!(
        clear,
        "the incumbent clears the disc itself at every checked instant"
    );
    // The disc lies inside its circumscribed square: the square's optimum is an upper bound
    // and its bound can't be below the disc's.
    let square = with_obstacles(&paper_problem(), vec![boxed([0.0, 0.3], [0.3, 0.6])], 4);
    let sq = global_optimum(&square, 18, ball, None, &GlobalSettings::default()).unwrap();
    assert_eq!(sq.status, GlobalStatus::Optimal);
    assert!(sol.lower_bound <= sq.cost.unwrap() * (1.0 + 1e-6));
    assert!(cost <= sq.cost.unwrap() * (1.0 + 1e-6));
    if sol.status == GlobalStatus::Optimal {
        assert!(sol.gap().unwrap() <= 1e-6);
    }
}

#[test]
fn the_incumbents_class_restricts_to_the_incumbent() {
    let p = paper_scene(4);
    let ball = Terminal::goal_ball(p.goal_tol);
    let sol = global_optimum(&p, 18, ball, None, &GlobalSettings::default()).unwrap();
    let cost = sol.cost.unwrap();
    // The class of the incumbent's path, recomputed from the path alone.
    let class = face_assignment(&p, &sol.states, &sol.controls).unwrap();
    assert_eq!(class.faces.len(), 18 * 4);
    let restricted = restricted_optimum(&p, 18, ball, &class).unwrap();
    assert!(
        rel(restricted.cost.unwrap(), cost) < 1e-6,
        "{:?} vs {cost}",
        restricted.cost
    );
    assert!(collision_checks(&p, &restricted.controls).0);
    let restricted = restricted_optimum(&p, 18, ball, &sol.faces).unwrap();
    assert!(rel(restricted.cost.unwrap(), cost) < 1e-6);
    // Every checked state of the incumbent is outside the face each class holds.
    let o = &p.obstacles.as_slice()[0];
    let exact = p.propagator_with(IntegratorKind::Exact).unwrap();
    let checker = p.collision_checker(&exact);
    for k in 0..18 {
        let mut j = 0;
        let mut check = |x: &SVector<f64, 2>| {
            j += 1;
            for faces in [&class, &sol.faces] {
                let face = faces.get(k, j, 0).unwrap().face(o).unwrap();
                assert!(face.outside_by(o.project(x)) >= 0.0, "k = {k}, j = {j}");
            }
        };
        checker.for_each_between(&sol.states[k], &sol.controls[k], |x| {
            check(x.unwrap());
            true
        });
        check(&sol.states[k + 1]);
    }
    // A class the free optimum's path has (it crosses the box): its restriction is dearer
    // than the free optimum and no cheaper than the global optimum.
    let free = solve_qp(&p.without_obstacles(), 18, ball, QpOptions::default()).unwrap();
    let crossing = face_assignment(&p, &free.states, &free.controls).unwrap();
    let polished = restricted_optimum(&p, 18, ball, &crossing).unwrap();
    if let Some(c) = polished.cost {
        assert!(c >= cost * (1.0 - 1e-6) && c > free.cost.unwrap());
        assert!(collision_checks(&p, &polished.controls).0);
    }
    // A class that does not fit is an error.
    let short = FaceAssignment {
        faces: class.faces[..10].to_vec(),
        ..class.clone()
    };
    assert!(restricted_optimum(&p, 18, ball, &short).is_err());
}

#[test]
fn a_given_incumbent_seeds_the_search() {
    let p = paper_scene(4);
    let ball = Terminal::goal_ball(p.goal_tol);
    let settings = GlobalSettings::default();
    let cold = global_optimum(&p, 18, ball, None, &settings).unwrap();
    let warm = global_optimum(&p, 18, ball, Some(&cold.controls), &settings).unwrap();
    assert_eq!(warm.status, GlobalStatus::Optimal);
    assert!(rel(warm.cost.unwrap(), cold.cost.unwrap()) < 1e-6);
    assert!(warm.nodes <= cold.nodes, "{} > {}", warm.nodes, cold.nodes);
    // A colliding path (the free optimum's) is not an incumbent, but its class is tried.
    let free = solve_qp(&p.without_obstacles(), 18, ball, QpOptions::default()).unwrap();
    let seeded = global_optimum(&p, 18, ball, Some(&free.controls), &settings).unwrap();
    assert!(rel(seeded.cost.unwrap(), cold.cost.unwrap()) < 1e-6);
    // The wrong number of controls is an error.
    assert!(global_optimum(&p, 18, ball, Some(&free.controls[..5]), &settings).is_err());
}

#[test]
fn limits_leave_the_gap_open_with_valid_numbers() {
    let p = paper_scene(4);
    let ball = Terminal::goal_ball(p.goal_tol);
    let optimum = global_optimum(&p, 14, ball, None, &GlobalSettings::default())
        .unwrap()
        .cost
        .unwrap();
    let settings = GlobalSettings {
        node_limit: 3,
        ..GlobalSettings::default()
    };
    let sol = global_optimum(&p, 14, ball, None, &settings).unwrap();
    assert_eq!(sol.status, GlobalStatus::GapOpen);
    assert!(sol.open_nodes > 0 && sol.nodes < 20);
    assert!(
        sol.lower_bound <= optimum,
        "{} > {optimum}",
        sol.lower_bound
    );
    if let Some(c) = sol.cost {
        assert!(c >= optimum * (1.0 - 1e-6));
        assert!(collision_checks(&p, &sol.controls).0);
    }
}

#[test]
fn the_best_horizon_is_bracketed_by_the_per_horizon_optima() {
    // The time-energy cost (rho = 1) has an interior best horizon: measured N = 23.
    let mut p = paper_scene(4);
    p.cost = ocp::RunningCost::control_energy().with_time_weight(1.0);
    let ball = Terminal::goal_ball(p.goal_tol);
    let settings = GlobalSettings::default();
    let range = 19..=27;
    let best = global_best_horizon(&p, range.clone(), ball, &settings).unwrap();
    let per_n_solutions: Vec<_> = range
        .clone()
        .map(|n| global_optimum(&p, n, ball, None, &settings).unwrap())
        .collect();
    let per_n: Vec<f64> = per_n_solutions.iter().map(|s| s.cost.unwrap()).collect();
    let (n_min, j_min) = per_n
        .iter()
        .enumerate()
        .map(|(i, j)| (19 + i, *j))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(
        n_min > 19 && n_min < 27,
        "an interior best horizon, got {n_min}"
    );
    assert_eq!(best.status, GlobalStatus::Optimal);
    assert!(best.lower_bound <= best.cost.unwrap());
    assert!(best.lower_bound <= j_min);
    assert!(
        rel(best.cost.unwrap(), j_min) < 1e-6,
        "{:?} vs {j_min}",
        best.cost
    );
    assert_eq!(best.best_steps, Some(n_min));
    assert_eq!(best.horizons.len(), 9);
    for h in &best.horizons {
        let j = per_n[h.n_steps - 19];
        assert!(h.lower_bound <= j * (1.0 + 1e-9), "N = {}", h.n_steps);
        if let Some(c) = h.cost {
            assert!(c >= j * (1.0 - 1e-6));
        }
        assert!(h.dominated || h.cost.is_some());
    }
    // The searches already done at some N (the minimum's and two others) enter as they are:
    // the same certified bracket, fewer nodes solved afresh.
    let known: Vec<_> = per_n_solutions
        .iter()
        .filter(|s| [19, 22, n_min].contains(&s.n_steps))
        .cloned()
        .collect();
    let given = global_best_horizon_given(&p, range.clone(), ball, &settings, &known).unwrap();
    assert_eq!(given.status, GlobalStatus::Optimal);
    assert_eq!(given.best_steps, Some(n_min));
    assert_eq!(
        given.cost,
        Some(j_min),
        "the given search at N* is the minimum"
    );
    assert!(given.lower_bound <= j_min);
    assert!(rel(given.lower_bound, best.lower_bound) < 1e-6);
    assert_eq!(given.horizons.len(), 9);
    let fresh: usize = given
        .horizons
        .iter()
        .filter(|h| !known.iter().any(|k| k.n_steps == h.n_steps))
        .map(|h| h.nodes)
        .sum();
    let before: usize = best
        .horizons
        .iter()
        .filter(|h| !known.iter().any(|k| k.n_steps == h.n_steps))
        .map(|h| h.nodes)
        .sum();
    assert!(fresh <= before, "{fresh} nodes searched afresh > {before}");
    for h in &given.horizons {
        let j = per_n[h.n_steps - 19];
        assert!(h.lower_bound <= j * (1.0 + 1e-9), "N = {}", h.n_steps);
        assert!(h.dominated || h.cost.is_some() || h.n_steps == n_min);
    }
    // A given search of another terminal is refused.
    let mut exact = per_n_solutions[0].clone();
    exact.terminal = Terminal::Exact;
    assert!(global_best_horizon_given(&p, range, ball, &settings, &[exact]).is_err());
}

#[test]
fn bad_input_is_an_error() {
    let pend = Problem {
        system: Pendulum {
            g: 9.81,
            l: 1.0,
            b: 0.0,
        },
        cost: ocp::RunningCost::control_energy(),
        x0: Vector2::zeros(),
        goal: Vector2::new(1.0, 0.0),
        goal_tol: 0.1,
        state_box: BoxBounds::new(Vector2::repeat(-5.0), Vector2::repeat(5.0)),
        control_box: BoxBounds::new(Vector1::new(-1.0), Vector1::new(1.0)),
        dt: 0.1,
        t_max: 10.0,
        integrator: IntegratorKind::Rk4 { steps: 1 },
        obstacles: Obstacles::default(),
    };
    let s = GlobalSettings::default();
    assert!(matches!(
        global_optimum(&pend, 10, Terminal::Exact, None, &s),
        Err(reference::ReferenceError::NotLinear(_))
    ));
    let p = paper_scene(4);
    let bad = GlobalSettings { disc_sides: 2, ..s };
    assert!(global_optimum(&p, 10, Terminal::Exact, None, &bad).is_err());
    assert!(global_optimum(&p, 0, Terminal::Exact, None, &s).is_err());
}
