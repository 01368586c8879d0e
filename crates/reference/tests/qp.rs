//! The Clarabel reference: feasibility of its trajectories, re-simulation, convergence to
//! Pontryagin as dt -> 0, agreement with shooting under an active bound, infeasibility, and
//! the generic core on a system with 4 states and 2 controls.

mod common;

use common::{oscillator, paper_problem};
use nalgebra::{SMatrix, SVector, Vector2};
use ocp::{BoxBounds, IntegratorKind, LinearForm, Problem, RunningCost, System};
use reference::{
    Formulation, QpOptions, Status, Terminal, solve_pmp, solve_qp, unconstrained_costs,
};

/// Checks every constraint of a solved QP against the problem, to solver tolerance.
fn assert_feasible<const NX: usize, const NU: usize, S: System<NX, NU>>(
    p: &Problem<NX, NU, S>,
    sol: &reference::QpSolution<NX, NU>,
) {
    assert!(sol.status.is_solved(), "{:?}", sol.status);
    assert_eq!(sol.states.len(), sol.n_steps + 1);
    assert_eq!(sol.controls.len(), sol.n_steps);
    assert_eq!(sol.states[0], p.x0);
    let lin = p.system.linear_form().unwrap();
    let zoh = ocp::integrator::ZeroOrderHold::new(&lin.a, &lin.b, p.dt);
    for k in 0..sol.n_steps {
        let r = sol.states[k + 1] - zoh.ad * sol.states[k] - zoh.bd * sol.controls[k];
        assert!(r.amax() < 1e-9, "dynamics residual {} at k = {k}", r.amax());
        for i in 0..NU {
            let u = sol.controls[k][i];
            assert!(u <= p.control_box.max[i] + 1e-8 && u >= p.control_box.min[i] - 1e-8);
        }
        if sol.state_box {
            for i in 0..NX {
                let x = sol.states[k + 1][i];
                assert!(x <= p.state_box.max[i] + 1e-8 && x >= p.state_box.min[i] - 1e-8);
            }
        }
    }
    let miss = (sol.states[sol.n_steps] - p.goal).norm();
    match sol.terminal {
        Terminal::Exact => assert!(miss < 1e-8, "terminal miss {miss}"),
        Terminal::Ball { tol } => assert!(miss <= tol + 1e-8, "terminal miss {miss} > {tol}"),
    }
    assert!((miss - sol.terminal_error.unwrap()).abs() < 1e-15);
    assert!(sol.dynamics_residual.unwrap() < 1e-9);
}

#[test]
fn paper_case_qp_is_feasible_and_resimulates_exactly() {
    let p = paper_problem();
    let exact = p.propagator_with(IntegratorKind::Exact).unwrap();
    for terminal in [Terminal::Exact, Terminal::goal_ball(p.goal_tol)] {
        for n in [10, 18, 40] {
            let sol = solve_qp(&p, n, terminal, QpOptions::default()).unwrap();
            assert_eq!(sol.status, Status::Solved);
            // The state box is inactive: the screened condensed program is the optimum.
            assert_eq!((sol.formulation, sol.solves), (Formulation::Condensed, 1));
            assert_feasible(&p, &sol);
            // Re-simulating the controls with ocp's exact integrator gives the QP's states
            // and its cost.
            let roll = exact.rollout(&p.x0, &sol.controls).unwrap();
            for (k, (x, _)) in roll.iter().enumerate() {
                assert!((x - sol.states[k]).amax() < 1e-9, "k = {k}");
            }
            let j = sol.cost.unwrap();
            assert!((roll[n].1 - j).abs() < 1e-12 * j.max(1.0));
        }
    }
}

#[test]
fn active_state_box_uses_the_sparse_program_and_resimulates_exactly() {
    // From (1.5, 0) to (-1.5, 0) in 3.5 s: the free circle dips to x2 = -1.5; the box cuts it
    // at -1.2, so the screened (condensed) optimum violates the box and the sparse QP runs.
    let mut p = oscillator(1.0, [1.5, 0.0], [-1.5, 0.0], 3.0, 0.1);
    let free = solve_qp(&p, 35, Terminal::Exact, QpOptions::default()).unwrap();
    p.state_box = BoxBounds::new(Vector2::new(-2.0, -1.2), Vector2::new(2.0, 2.0));
    let exact = p.propagator_with(IntegratorKind::Exact).unwrap();
    for terminal in [Terminal::Exact, Terminal::Ball { tol: 0.1 }] {
        let sol = solve_qp(&p, 35, terminal, QpOptions::default()).unwrap();
        assert_eq!(
            (sol.formulation, sol.solves),
            (Formulation::Sparse, 2),
            "{terminal:?}"
        );
        assert_feasible(&p, &sol);
        let lowest = sol
            .states
            .iter()
            .map(|x| x[1])
            .fold(f64::INFINITY, f64::min);
        assert!(
            (lowest + 1.2).abs() < 1e-7,
            "the box is active: min x2 = {lowest}"
        );
        let roll = exact.rollout(&p.x0, &sol.controls).unwrap();
        for (k, (x, _)) in roll.iter().enumerate() {
            assert!((x - sol.states[k]).amax() < 1e-9, "k = {k}");
        }
        assert!((roll[35].1 - sol.cost.unwrap()).abs() < 1e-12);
        if terminal == Terminal::Exact {
            assert!(sol.cost.unwrap() > free.cost.unwrap());
        }
    }
    // Without the box the condensed program alone is the QP.
    let sol = solve_qp(&p, 35, Terminal::Exact, QpOptions { state_box: false }).unwrap();
    assert_eq!((sol.formulation, sol.solves), (Formulation::Condensed, 1));
    assert!((sol.cost.unwrap() - free.cost.unwrap()).abs() < 1e-9);
}

#[test]
fn paper_case_figures_at_18_steps() {
    let p = paper_problem();
    let exact = solve_qp(&p, 18, Terminal::Exact, QpOptions::default()).unwrap();
    let ball = solve_qp(
        &p,
        18,
        Terminal::goal_ball(p.goal_tol),
        QpOptions::default(),
    )
    .unwrap();
    let (je, jb) = (exact.cost.unwrap(), ball.cost.unwrap());
    // Bounds are inactive at N = 18, so the closed-form discrete Gramian value is the optimum.
    let le = unconstrained_costs(&p, 18, Terminal::Exact).unwrap()[17].unwrap();
    let lb = unconstrained_costs(&p, 18, Terminal::goal_ball(p.goal_tol)).unwrap()[17].unwrap();
    assert!((je - le).abs() < 1e-8 * le, "{je} vs {le}");
    assert!((jb - lb).abs() < 1e-8 * lb, "{jb} vs {lb}");
    assert!((je - 0.743_512_723).abs() < 1e-8, "{je}");
    assert!((jb - 0.639_432_769).abs() < 1e-8, "{jb}");
    // The paper's tree path of 18 steps costs 3.006: about 4.7 times the optimum.
    println!(
        "J*_QP(18): exact {je:.9}, ball {jb:.9}; paper/ball = {:.2}",
        3.006 / jb
    );
}

fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|e| format!("{e:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// J_QP(dt) - J_PMP over a dt series at fixed T: the error and the observed orders.
fn convergence(
    p: &Problem<2, 1, ocp::Oscillator>,
    t: f64,
    terminal: Terminal,
) -> (Vec<f64>, Vec<f64>) {
    let pmp = solve_pmp(p, t, terminal).unwrap().cost.unwrap();
    let errors: Vec<f64> = [0.2, 0.1, 0.05, 0.025]
        .iter()
        .map(|&dt| {
            let n = (t / dt).round() as usize;
            let q = Problem { dt, ..p.clone() };
            let sol = solve_qp(&q, n, terminal, QpOptions::default()).unwrap();
            assert_feasible(&q, &sol);
            sol.cost.unwrap() - pmp
        })
        .collect();
    let orders = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    (errors, orders)
}

#[test]
fn qp_converges_to_pontryagin_at_second_order() {
    // Piecewise-constant controls approximate the optimal sinusoid to O(dt); the Gramian of
    // the projected input differs from W(T) by O(dt^2), so J*_QP - J*_PMP = O(dt^2).
    let cases = [
        (paper_problem(), 2.0),
        (oscillator(0.0, [0.0, 0.0], [1.0, 0.0], 1e3, 0.1), 2.0),
        (oscillator(2.5, [0.5, -1.0], [-1.0, 1.0], 1e3, 0.1), 4.0),
    ];
    for (p, t) in cases {
        for terminal in [Terminal::Exact, Terminal::Ball { tol: 0.1 }] {
            let (errors, orders) = convergence(&p, t, terminal);
            println!(
                "w {} {terminal:?}: errors {}, orders {orders:.4?}",
                p.system.omega,
                sci(&errors)
            );
            assert!(
                errors.iter().all(|e| *e > 0.0),
                "the QP is a restriction of the PMP problem"
            );
            for q in orders {
                assert!((q - 2.0).abs() < 0.05, "order {q}");
            }
        }
    }
}

#[test]
fn qp_converges_with_an_active_bound() {
    // With the bound active the error is still positive and shrinks; the order is measured.
    let p = oscillator(1.0, [0.0, 0.0], [1.0, 1.0], 1.0, 0.1);
    let (errors, orders) = convergence(&p, 1.8, Terminal::Exact);
    println!("bounded: errors {}, orders {orders:.4?}", sci(&errors));
    assert!(errors.iter().all(|e| *e > 0.0));
    for q in orders {
        assert!(q > 1.8, "order {q}");
    }
}

#[test]
fn shooting_and_qp_agree_at_small_dt_with_an_active_bound() {
    let cases = [
        (
            oscillator(0.0, [0.0, 0.0], [1.0, 0.0], 1.2, 0.002),
            2.0,
            Terminal::Exact,
        ),
        (
            oscillator(1.0, [0.0, 0.0], [1.0, 1.0], 1.0, 0.002),
            1.8,
            Terminal::Exact,
        ),
        (
            oscillator(1.0, [0.0, 0.0], [1.0, 1.0], 0.95, 0.002),
            1.8,
            Terminal::Ball { tol: 0.1 },
        ),
        (
            oscillator(2.5, [1.5, 0.0], [-1.0, 1.0], 0.2, 0.002),
            9.0,
            Terminal::Exact,
        ),
    ];
    for (p, t, terminal) in cases {
        let pmp = solve_pmp(&p, t, terminal).unwrap();
        assert!(!pmp.switch_times.is_empty(), "the bound must be active");
        let n = (t / p.dt).round() as usize;
        let qp = solve_qp(&p, n, terminal, QpOptions { state_box: false }).unwrap();
        assert_feasible(&p, &qp);
        let (jp, jq) = (pmp.cost.unwrap(), qp.cost.unwrap());
        assert!(jq >= jp - 1e-9 && jq - jp < 1e-5 * jp, "{jq} vs {jp}");
        // The QP's controls follow the saturated sinusoid (sampled mid-step).
        let du = (0..n)
            .map(|k| (qp.controls[k][0] - pmp.control((k as f64 + 0.5) * p.dt).unwrap()[0]).abs())
            .fold(0.0, f64::max);
        assert!(du < 1e-2, "max |u_QP - u_PMP| = {du}");
        println!(
            "w {} {terminal:?}: J_PMP {jp:.9}, J_QP {jq:.9}, max du {du:.2e}",
            p.system.omega
        );
    }
}

#[test]
fn out_of_reach_is_infeasible_for_both_references() {
    // |u| <= 1, rest to rest over d = 1 needs T >= 2; 19 steps of 0.1 are too short.
    let p = oscillator(0.0, [0.0, 0.0], [1.0, 0.0], 1.0, 0.1);
    let qp = solve_qp(&p, 19, Terminal::Exact, QpOptions::default()).unwrap();
    assert_eq!(qp.status, Status::Infeasible);
    assert!(qp.cost.is_none() && qp.controls.is_empty() && qp.states.is_empty());
    assert_eq!(
        solve_pmp(&p, 1.9, Terminal::Exact).unwrap().status,
        Status::Infeasible
    );
    // 20 steps (T = 2) is exactly the bang-bang transfer, 21 is comfortably feasible.
    let qp = solve_qp(&p, 21, Terminal::Exact, QpOptions::default()).unwrap();
    assert_feasible(&p, &qp);
    // The goal ball out of reach in 1 s.
    let qp = solve_qp(&p, 10, Terminal::Ball { tol: 0.1 }, QpOptions::default()).unwrap();
    assert_eq!(qp.status, Status::Infeasible);
    assert_eq!(
        solve_pmp(&p, 1.0, Terminal::Ball { tol: 0.1 })
            .unwrap()
            .status,
        Status::Infeasible
    );
    // The state box makes a reachable goal infeasible: the box forbids the overshoot.
    let mut q = oscillator(1.0, [0.0, 0.0], [1.0, 1.0], 3.0, 0.1);
    q.state_box = BoxBounds::new(Vector2::new(-2.0, -2.0), Vector2::new(2.0, 0.8));
    let boxed = solve_qp(&q, 18, Terminal::Exact, QpOptions::default()).unwrap();
    assert_eq!(boxed.status, Status::Infeasible);
    assert_eq!((boxed.formulation, boxed.solves), (Formulation::Sparse, 2));
    let free = solve_qp(&q, 18, Terminal::Exact, QpOptions { state_box: false }).unwrap();
    assert_eq!(free.status, Status::Solved);
    // One step cannot hit a point of the plane exactly, but can reach a ball.
    let p = oscillator(1.0, [0.0, 0.0], [0.0, 0.1], 3.0, 0.1);
    assert_eq!(
        solve_qp(&p, 1, Terminal::Exact, QpOptions::default())
            .unwrap()
            .status,
        Status::Infeasible
    );
    let one = solve_qp(&p, 1, Terminal::Ball { tol: 0.05 }, QpOptions::default()).unwrap();
    assert_feasible(&p, &one);
}

#[test]
fn bad_input_is_an_error_not_a_status() {
    let p = paper_problem();
    assert!(solve_qp(&p, 0, Terminal::Exact, QpOptions::default()).is_err());
    assert!(solve_qp(&p, 5, Terminal::Ball { tol: 0.0 }, QpOptions::default()).is_err());
}

#[test]
fn results_serialise_to_json() {
    let p = paper_problem();
    let sol = solve_qp(&p, 18, Terminal::goal_ball(0.1), QpOptions::default()).unwrap();
    let v: serde_json::Value = serde_json::to_value(&sol).unwrap();
    assert_eq!(v["status"], "solved");
    assert_eq!(v["terminal"]["kind"], "ball");
    assert_eq!(v["states"][0], serde_json::json!([0.0, 0.0]));
    assert_eq!(v["controls"].as_array().unwrap().len(), 18);
    let back: reference::QpSolution<2, 1> = serde_json::from_value(v).unwrap();
    // (serde_json's default float parsing may differ from the written value in the last bit.)
    assert_eq!(
        (back.status, back.n_steps, back.formulation),
        (sol.status, sol.n_steps, sol.formulation)
    );
    assert!((back.cost.unwrap() - sol.cost.unwrap()).abs() < 1e-15);
    // An infeasible result round-trips too (no NaN in the JSON).
    let none = solve_qp(&p, 3, Terminal::Exact, QpOptions::default()).unwrap();
    assert_eq!(none.status, Status::Infeasible);
    let text = serde_json::to_string(&none).unwrap();
    let back: reference::QpSolution<2, 1> = serde_json::from_str(&text).unwrap();
    assert_eq!(back.status, Status::Infeasible);
    let best =
        reference::best_horizon(&p, 30, Terminal::goal_ball(0.1), QpOptions::default()).unwrap();
    let back: reference::BestHorizon<2, 1> =
        serde_json::from_str(&serde_json::to_string(&best).unwrap()).unwrap();
    assert_eq!(back.best_steps, best.best_steps);
    let pmp = solve_pmp(&p, 1.8, Terminal::Exact).unwrap();
    let v: serde_json::Value = serde_json::to_value(&pmp).unwrap();
    assert_eq!(v["method"], "closed_form");
    assert!(v["samples"][0]["x"].is_array());
    let back: reference::PmpSolution = serde_json::from_value(v).unwrap();
    assert_eq!(back.cost, pmp.cost);
}

/// Two double integrators (x, y, vx, vy), u = (ax, ay): the generic core with NX = 4, NU = 2.
#[derive(Debug, Clone, Copy)]
struct PointMass;

impl System<4, 2> for PointMass {
    fn name(&self) -> &'static str {
        "point_mass"
    }
    fn dynamics(&self, x: &SVector<f64, 4>, u: &SVector<f64, 2>) -> SVector<f64, 4> {
        SVector::<f64, 4>::new(x[2], x[3], u[0], u[1])
    }
    fn linear_form(&self) -> Option<LinearForm<4, 2>> {
        let mut a = SMatrix::<f64, 4, 4>::zeros();
        a[(0, 2)] = 1.0;
        a[(1, 3)] = 1.0;
        let mut b = SMatrix::<f64, 4, 2>::zeros();
        b[(2, 0)] = 1.0;
        b[(3, 1)] = 1.0;
        Some(LinearForm { a, b })
    }
    fn state_names(&self) -> [&'static str; 4] {
        ["x", "y", "vx", "vy"]
    }
}

#[test]
fn generic_core_on_four_states_two_controls() {
    let weights = SVector::<f64, 2>::new(1.0, 4.0);
    let mut p = Problem {
        system: PointMass,
        cost: RunningCost::control_energy().with_energy_weights(weights),
        x0: SVector::<f64, 4>::zeros(),
        goal: SVector::<f64, 4>::new(1.0, -0.5, 0.0, 0.0),
        goal_tol: 0.05,
        state_box: BoxBounds::new(SVector::repeat(-5.0), SVector::repeat(5.0)),
        control_box: BoxBounds::new(SVector::repeat(-10.0), SVector::repeat(10.0)),
        dt: 0.05,
        t_max: 10.0,
        integrator: IntegratorKind::Exact,
        obstacles: Default::default(),
    };
    let n = 40; // T = 2
    let sol = solve_qp(&p, n, Terminal::Exact, QpOptions::default()).unwrap();
    assert_feasible(&p, &sol);
    // Inactive bounds: the QP equals the closed-form discrete optimum, and as dt -> 0 each axis
    // tends to the rest-to-rest value r 6 d^2 / T^3 (here 0.75 + 4 * 0.1875 = 1.5).
    let l = unconstrained_costs(&p, n, Terminal::Exact).unwrap()[n - 1].unwrap();
    let j = sol.cost.unwrap();
    assert!((j - l).abs() < 1e-8 * l, "{j} vs {l}");
    assert!(j > 1.5 && j < 1.5 * 1.01, "{j}");
    // The control bound on ay (the unbounded optimum peaks at 6 d / T^2 = 0.75) becomes active: the QP costs more and respects it.
    p.control_box = BoxBounds::new(
        SVector::<f64, 2>::new(-10.0, -0.6),
        SVector::<f64, 2>::new(10.0, 0.6),
    );
    let bounded = solve_qp(&p, n, Terminal::Exact, QpOptions::default()).unwrap();
    assert_feasible(&p, &bounded);
    assert!(bounded.cost.unwrap() > j);
    let ball = solve_qp(&p, n, Terminal::Ball { tol: 0.05 }, QpOptions::default()).unwrap();
    assert_feasible(&p, &ball);
    assert!(ball.cost.unwrap() < bounded.cost.unwrap());
}
