//! Sequential convex programming: it reproduces the QP on the oscillator (exact zero-order
//! hold) from both warm starts, converges on a nonlinear pendulum defined here, and its
//! discrete Jacobians agree with finite differences of the propagator.

use std::f64::consts::PI;
use std::path::PathBuf;

use nalgebra::{SMatrix, SVector, Vector1, Vector2};
use ocp::{BoxBounds, IntegratorKind, Oscillator, Problem, RunningCost, System};
use reference::discretize::{Linearizer, continuous_jacobians};
use reference::{
    JacobianSource, QpOptions, ScpOptions, ScpSolution, Status, Terminal, WarmStart, WarmStartKind,
    solve_qp, solve_scp,
};

/// The paper's problem, read from problems/oscillator.toml (its integrator is `exact`).
fn paper_problem() -> Problem<2, 1, Oscillator> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&path).expect("problems/oscillator.toml loads");
    #[allow(unreachable_patterns)]
    match def.problem {
        ocp::AnyProblem::Oscillator(p) => p,
        _ => panic!("problems/oscillator.toml is not an oscillator"),
    }
}

/// A damped pendulum theta'' = -(g/l) sin(theta) - b theta' + u, local to this test.
#[derive(Debug, Clone)]
struct TestPendulum {
    g_over_l: f64,
    damping: f64,
    /// Whether `jacobians` returns the analytic Jacobians (else `None`: finite differences).
    analytic: bool,
}

impl System<2, 1> for TestPendulum {
    fn name(&self) -> &'static str {
        "test-pendulum"
    }

    fn dynamics(&self, x: &SVector<f64, 2>, u: &SVector<f64, 1>) -> SVector<f64, 2> {
        Vector2::new(
            x[1],
            -self.g_over_l * x[0].sin() - self.damping * x[1] + u[0],
        )
    }

    fn jacobians(
        &self,
        x: &SVector<f64, 2>,
        _u: &SVector<f64, 1>,
    ) -> Option<(SMatrix<f64, 2, 2>, SMatrix<f64, 2, 1>)> {
        self.analytic.then(|| {
            (
                SMatrix::<f64, 2, 2>::new(0.0, 1.0, -self.g_over_l * x[0].cos(), -self.damping),
                SMatrix::<f64, 2, 1>::new(0.0, 1.0),
            )
        })
    }

    fn state_names(&self) -> [&'static str; 2] {
        ["theta", "omega"]
    }
}

/// Swing-up: from hanging at rest to upright within the goal ball, |u| <= u_max (below g/l,
/// so the pendulum must swing), rk4 with 2 sub-steps per dt = 0.1.
fn pendulum(u_max: f64, analytic: bool, integrator: IntegratorKind) -> Problem<2, 1, TestPendulum> {
    Problem {
        system: TestPendulum {
            g_over_l: 9.81,
            damping: 0.1,
            analytic,
        },
        cost: RunningCost::control_energy(),
        x0: Vector2::new(0.0, 0.0),
        goal: Vector2::new(PI, 0.0),
        goal_tol: 0.1,
        state_box: BoxBounds::new(Vector2::new(-2.0 * PI, -8.0), Vector2::new(2.0 * PI, 8.0)),
        control_box: BoxBounds::new(Vector1::new(-u_max), Vector1::new(u_max)),
        dt: 0.1,
        t_max: 10.0,
        integrator,
        obstacles: Default::default(),
    }
}

const RK4: IntegratorKind = IntegratorKind::Rk4 { steps: 2 };

/// Deterministic controls that wander through the box (a non-trivial warm start).
fn wiggly_controls(n: usize, amplitude: f64) -> Vec<SVector<f64, 1>> {
    (0..n)
        .map(|k| Vector1::new(amplitude * (1.7 * k as f64 + 0.3).sin()))
        .collect()
}

/// The returned path re-simulates to its states and cost, holds every bound and reaches the
/// terminal set.
fn assert_resimulates_feasibly<const NX: usize, const NU: usize, S: System<NX, NU>>(
    p: &Problem<NX, NU, S>,
    sol: &ScpSolution<NX, NU>,
) {
    assert!(sol.feasible, "{}: infeasible", sol.status);
    assert_eq!(sol.controls.len(), sol.n_steps);
    assert_eq!(sol.states.len(), sol.n_steps + 1);
    let roll = p
        .propagator()
        .unwrap()
        .rollout(&p.x0, &sol.controls)
        .unwrap();
    for (k, (x, _)) in roll.iter().enumerate() {
        assert_eq!(*x, sol.states[k], "state {k} is not the propagator rollout");
    }
    assert_eq!(roll[sol.n_steps].1, sol.cost);
    for u in &sol.controls {
        for i in 0..NU {
            assert!(u[i] <= p.control_box.max[i] && u[i] >= p.control_box.min[i]);
        }
    }
    for x in &sol.states[1..] {
        for i in 0..NX {
            assert!(x[i] <= p.state_box.max[i] + 1e-6 && x[i] >= p.state_box.min[i] - 1e-6);
        }
    }
    let d = (sol.states[sol.n_steps] - p.goal).norm();
    assert_eq!(d, sol.terminal_distance);
    assert!(d <= sol.terminal.radius() + 1e-6, "terminal distance {d}");
    // Accepted steps never increase the merit (at a fixed penalty weight).
    assert_eq!(sol.merit.len(), sol.history.len() + 1);
    for (i, h) in sol.history.iter().enumerate() {
        let after = sol.history.get(i + 1).map_or(sol.penalty, |n| n.penalty);
        if after == h.penalty {
            assert!(
                sol.merit[i + 1] <= sol.merit[i],
                "merit increased: {:?}",
                sol.merit
            );
        }
    }
}

#[test]
fn oscillator_scp_reproduces_the_qp_from_both_warm_starts() {
    let base = paper_problem();
    assert_eq!(base.integrator, IntegratorKind::Exact);
    let options = ScpOptions::default();
    let mut worst: f64 = 0.0;
    for u_max in [3.0, 2.0, 1.0] {
        let mut p = base.clone();
        p.control_box = BoxBounds::new(Vector1::new(-u_max), Vector1::new(u_max));
        for n in [18, 40] {
            for terminal in [Terminal::Exact, Terminal::goal_ball(p.goal_tol)] {
                let qp = solve_qp(&p, n, terminal, QpOptions::default()).unwrap();
                assert_eq!(qp.status, Status::Solved);
                let j_qp = qp.cost.unwrap();
                for warm in [
                    WarmStart::Naive,
                    WarmStart::Controls(wiggly_controls(n, u_max)),
                ] {
                    let sol = solve_scp(&p, n, terminal, &warm, &options).unwrap();
                    assert_eq!(sol.status, Status::Solved, "{:?}", sol.history.last());
                    assert!(sol.exact_zoh);
                    assert_eq!(sol.warm_start, warm.kind());
                    assert_resimulates_feasibly(&p, &sol);
                    let rel = (sol.cost - j_qp).abs() / j_qp;
                    worst = worst.max(rel);
                    println!(
                        "|u| <= {u_max}, N = {n}, {terminal:?}, {}: J_scp = {:.10}, J_qp = {j_qp:.10}, rel {rel:.1e}, {} iterations, max |u| {:.3}, max |nu| {:.1e}",
                        sol.warm_start.name(),
                        sol.cost,
                        sol.iterations,
                        sol.max_abs_control,
                        sol.history
                            .iter()
                            .map(|s| s.max_virtual)
                            .fold(0.0, f64::max)
                    );
                    assert!(rel < 1e-6, "J_scp {} vs J_qp {j_qp}", sol.cost);
                    for (a, b) in sol.controls.iter().zip(&qp.controls) {
                        assert!((a - b).amax() < 1e-4, "controls differ: {a} vs {b}");
                    }
                }
            }
        }
    }
    println!("worst relative cost difference SCP vs QP: {worst:.2e}");
}

#[test]
fn oscillator_scp_reproduces_the_qp_with_an_active_state_box() {
    // From (1.5, 0) to (-1.5, 0) in 3.5 s with x2 >= -1.2: the box is active and the QP is
    // the sparse program (as in tests/qp.rs); SCP's soft box must land on the same optimum.
    let mut p = paper_problem();
    p.x0 = Vector2::new(1.5, 0.0);
    p.goal = Vector2::new(-1.5, 0.0);
    p.state_box = BoxBounds::new(Vector2::new(-2.0, -1.2), Vector2::new(2.0, 2.0));
    for terminal in [Terminal::Exact, Terminal::Ball { tol: 0.1 }] {
        let qp = solve_qp(&p, 35, terminal, QpOptions::default()).unwrap();
        assert_eq!(qp.formulation, reference::Formulation::Sparse);
        let j_qp = qp.cost.unwrap();
        for warm in [
            WarmStart::Naive,
            WarmStart::Controls(wiggly_controls(35, 3.0)),
        ] {
            let sol = solve_scp(&p, 35, terminal, &warm, &ScpOptions::default()).unwrap();
            assert_eq!(sol.status, Status::Solved);
            assert_resimulates_feasibly(&p, &sol);
            let rel = (sol.cost - j_qp).abs() / j_qp;
            println!(
                "active box, {terminal:?}, {}: J_scp = {:.10}, J_qp = {j_qp:.10}, rel {rel:.1e}, {} iterations, max box violation {:.1e}",
                sol.warm_start.name(),
                sol.cost,
                sol.iterations,
                sol.max_state_violation
            );
            assert!(rel < 1e-6);
        }
    }
}

/// SCP options for the pendulum: more iterations (SCP without the dynamics' curvature
/// converges linearly near a nonlinear optimum).
fn pendulum_options() -> ScpOptions {
    ScpOptions {
        max_iterations: 300,
        ..ScpOptions::default()
    }
}

#[test]
fn pendulum_swing_up_converges_and_resimulates_feasibly() {
    let ball = Terminal::Ball { tol: 0.1 };
    let n = 40;
    let p = pendulum(4.0, true, RK4);
    let options = pendulum_options();

    // From the naive start (hanging at rest, zero controls: infeasible).
    let naive = solve_scp(&p, n, ball, &WarmStart::Naive, &options).unwrap();
    println!(
        "pendulum naive: {} J = {:.9} in {} iterations (warm J = {:.3}, feasible {}), terminal distance {:.6}, max |u| {:.3}",
        naive.status,
        naive.cost,
        naive.iterations,
        naive.warm_start_cost,
        naive.warm_start_feasible,
        naive.terminal_distance,
        naive.max_abs_control,
    );
    assert_eq!(naive.status, Status::Solved);
    assert!(!naive.warm_start_feasible);
    assert_resimulates_feasibly(&p, &naive);

    // A feasible but suboptimal warm start: the exact-hit path (feasible for the ball).
    let exact = solve_scp(&p, n, Terminal::Exact, &WarmStart::Naive, &options).unwrap();
    println!(
        "pendulum exact hit, naive: {} J = {:.9} in {} iterations, terminal distance {:.1e}",
        exact.status, exact.cost, exact.iterations, exact.terminal_distance
    );
    assert!(exact.feasible && exact.terminal_distance < 1e-6);
    let start = WarmStart::Controls(exact.controls.clone());
    let sol = solve_scp(&p, n, ball, &start, &options).unwrap();
    println!(
        "pendulum ball from the exact-hit path: {} J = {:.9} (warm J = {:.9}) in {} iterations, terminal distance {:.6}",
        sol.status, sol.cost, sol.warm_start_cost, sol.iterations, sol.terminal_distance
    );
    assert_eq!(sol.warm_start, WarmStartKind::Controls);
    assert!(sol.warm_start_feasible);
    assert_eq!(sol.status, Status::Solved);
    assert_resimulates_feasibly(&p, &sol);
    assert!(
        sol.cost <= sol.warm_start_cost,
        "SCP made a feasible start worse"
    );

    // The finite-difference Jacobians find the same optimum as the analytic ones.
    let fd = ScpOptions {
        jacobians: JacobianSource::FiniteDifferences,
        ..options
    };
    let naive_fd = solve_scp(&p, n, ball, &WarmStart::Naive, &fd).unwrap();
    println!(
        "pendulum naive, finite-difference Jacobians: {} J = {:.9} in {} iterations",
        naive_fd.status, naive_fd.cost, naive_fd.iterations
    );
    assert_eq!(naive_fd.status, Status::Solved);
    assert!((naive_fd.cost - naive.cost).abs() < 1e-6 * naive.cost);
}

#[test]
fn scp_never_worsens_a_feasible_warm_start() {
    // Polishing: a feasible start (the exact-hit path) is returned improved or unchanged,
    // never worse, also when the iteration limit cuts SCP short.
    let p = pendulum(4.0, true, RK4);
    let ball = Terminal::Ball { tol: 0.1 };
    let exact = solve_scp(
        &p,
        40,
        Terminal::Exact,
        &WarmStart::Naive,
        &pendulum_options(),
    )
    .unwrap();
    assert!(exact.feasible);
    for max_iterations in [1, 2, 5, 300] {
        let options = ScpOptions {
            max_iterations,
            ..pendulum_options()
        };
        let sol = solve_scp(
            &p,
            40,
            ball,
            &WarmStart::Controls(exact.controls.clone()),
            &options,
        )
        .unwrap();
        assert!(sol.feasible);
        assert!(sol.cost <= sol.warm_start_cost);
        assert_resimulates_feasibly(&p, &sol);
        if max_iterations == 300 {
            assert_eq!(sol.status, Status::Solved);
        }
    }
}

#[test]
fn bad_warm_starts_are_errors() {
    let p = paper_problem();
    let ball = Terminal::goal_ball(p.goal_tol);
    let o = ScpOptions::default();
    assert!(
        solve_scp(
            &p,
            18,
            ball,
            &WarmStart::Controls(vec![Vector1::new(0.0); 17]),
            &o
        )
        .is_err()
    );
    assert!(
        solve_scp(
            &p,
            18,
            ball,
            &WarmStart::Controls(vec![Vector1::new(f64::NAN); 18]),
            &o
        )
        .is_err()
    );
    assert!(solve_scp(&p, 0, ball, &WarmStart::Naive, &o).is_err());
    // The `exact` integrator on a nonlinear system is rejected.
    assert!(
        solve_scp(
            &pendulum(4.0, true, IntegratorKind::Exact),
            18,
            ball,
            &WarmStart::Naive,
            &o
        )
        .is_err()
    );
}

/// Central finite differences of the propagator's one step x+ = F(x, u).
fn propagator_jacobians<const NX: usize, const NU: usize, S: System<NX, NU>>(
    p: &Problem<NX, NU, S>,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    h: f64,
) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let prop = p.propagator().unwrap();
    let f = |x: &SVector<f64, NX>, u: &SVector<f64, NU>| prop.step(x, 0.0, u).unwrap().0;
    let mut a = SMatrix::<f64, NX, NX>::zeros();
    for j in 0..NX {
        let (mut xp, mut xm) = (*x, *x);
        xp[j] += h;
        xm[j] -= h;
        a.set_column(j, &((f(&xp, u) - f(&xm, u)) / (2.0 * h)));
    }
    let mut b = SMatrix::<f64, NX, NU>::zeros();
    for j in 0..NU {
        let (mut up, mut um) = (*u, *u);
        up[j] += h;
        um[j] -= h;
        b.set_column(j, &((f(x, &up) - f(x, &um)) / (2.0 * h)));
    }
    (a, b)
}

#[test]
fn discrete_jacobians_match_finite_differences_of_the_propagator() {
    let points = [
        (Vector2::new(0.0, 0.0), 0.0),
        (Vector2::new(1.2, -0.7), 2.5),
        (Vector2::new(-2.9, 3.1), -3.7),
        (Vector2::new(PI, 0.1), 1.0),
    ];
    let dopri = IntegratorKind::Dopri5 {
        rtol: 1e-13,
        atol: 1e-13,
    };
    let mut worst: [f64; 3] = [0.0; 3];
    for integrator in [RK4, IntegratorKind::Rk4 { steps: 1 }, dopri] {
        let analytic = pendulum(4.0, true, integrator);
        let no_jac = pendulum(4.0, false, integrator);
        // The analytic path, the finite-difference fallback (the system returns None), and
        // forced finite differences.
        let lin_a = Linearizer::new(&analytic, JacobianSource::Analytic, 16).unwrap();
        let lin_none = Linearizer::new(&no_jac, JacobianSource::Analytic, 16).unwrap();
        let lin_fd = Linearizer::new(&analytic, JacobianSource::FiniteDifferences, 16).unwrap();
        assert!(!lin_a.is_exact_zoh());
        for (x, u) in points {
            let u = Vector1::new(u);
            // The continuous Jacobians themselves.
            let (fx, fu) = continuous_jacobians(&analytic.system, JacobianSource::Analytic, &x, &u);
            let (gx, gu) = continuous_jacobians(&no_jac.system, JacobianSource::Analytic, &x, &u);
            assert!((fx - gx).amax() < 1e-8 && (fu - gu).amax() < 1e-8);

            let (aa, ba) = lin_a.jacobians(&x, &u);
            let (an, bn) = lin_none.jacobians(&x, &u);
            let (af, bf) = lin_fd.jacobians(&x, &u);
            let (ap, bp) = propagator_jacobians(&analytic, &x, &u, 1e-5);
            let d_fd = (aa - an)
                .amax()
                .max((ba - bn).amax())
                .max((aa - af).amax())
                .max((ba - bf).amax());
            let d_prop = (aa - ap).amax().max((ba - bp).amax());
            let d_prop_fd = (af - ap).amax().max((bf - bp).amax());
            let slot = match integrator {
                IntegratorKind::Dopri5 { .. } => 2,
                IntegratorKind::Rk4 { steps: 1 } => 1,
                _ => 0,
            };
            worst[slot] = worst[slot].max(d_fd.max(d_prop).max(d_prop_fd));
            assert!(d_fd < 1e-7, "analytic vs finite differences: {d_fd:e}");
            assert!(
                d_prop < 1e-6,
                "{integrator:?}: analytic vs propagator: {d_prop:e}"
            );
            assert!(
                d_prop_fd < 1e-6,
                "{integrator:?}: fd vs propagator: {d_prop_fd:e}"
            );
        }
    }
    println!(
        "largest Jacobian discrepancy: rk4 (2 steps) {:.1e}, rk4 (1 step) {:.1e}, dopri5 {:.1e}",
        worst[0], worst[1], worst[2]
    );

    // Linear system, exact integrator: the exact zero-order hold; with rk4 the variational
    // Jacobians match finite differences of the rk4 step.
    let p = paper_problem();
    let lin = Linearizer::new(&p, JacobianSource::Analytic, 16).unwrap();
    assert!(lin.is_exact_zoh());
    let l = p.system.linear_form().unwrap();
    let zoh = ocp::integrator::ZeroOrderHold::new(&l.a, &l.b, p.dt);
    let (a, b) = lin.jacobians(&Vector2::new(0.3, -0.2), &Vector1::new(1.0));
    assert_eq!((a, b), (zoh.ad, zoh.bd));
    let mut q = p.clone();
    q.integrator = RK4;
    let lin = Linearizer::new(&q, JacobianSource::Analytic, 16).unwrap();
    let (a, b) = lin.jacobians(&Vector2::new(0.3, -0.2), &Vector1::new(1.0));
    let (ap, bp) = propagator_jacobians(&q, &Vector2::new(0.3, -0.2), &Vector1::new(1.0), 1e-5);
    assert!((a - ap).amax() < 1e-8 && (b - bp).amax() < 1e-8);
    assert!((a - zoh.ad).amax() < 1e-6 && (b - zoh.bd).amax() < 1e-6);
}

#[test]
fn a_penalty_below_the_multipliers_is_raised() {
    // w = 0.01 is far below the terminal multiplier (about 1): the penalised optimum misses
    // the goal, SCP raises w by 10 until the penalty is exact and lands on the QP optimum.
    let p = paper_problem();
    let options = ScpOptions {
        penalty: 0.01,
        ..ScpOptions::default()
    };
    let qp = solve_qp(&p, 18, Terminal::Exact, QpOptions::default()).unwrap();
    let sol = solve_scp(&p, 18, Terminal::Exact, &WarmStart::Naive, &options).unwrap();
    println!(
        "raised penalty: {} J = {:.10} (QP {:.10}), final w = {}, {} iterations",
        sol.status,
        sol.cost,
        qp.cost.unwrap(),
        sol.penalty,
        sol.iterations
    );
    assert_eq!(sol.status, Status::Solved);
    assert!(sol.penalty > 0.01);
    assert!((sol.cost - qp.cost.unwrap()).abs() < 1e-6 * qp.cost.unwrap());
    assert_resimulates_feasibly(&p, &sol);
}

#[test]
fn unreachable_goals_are_locally_infeasible() {
    // |u| <= 0.1 cannot reach (1, 1) in 1.8 s: the QP proves it, SCP converges to the
    // least-violation point and says so.
    let mut p = paper_problem();
    p.control_box = BoxBounds::new(Vector1::new(-0.1), Vector1::new(0.1));
    let ball = Terminal::goal_ball(p.goal_tol);
    assert!(
        solve_qp(&p, 18, ball, QpOptions::default())
            .unwrap()
            .status
            .is_infeasible()
    );
    let sol = solve_scp(&p, 18, ball, &WarmStart::Naive, &ScpOptions::default()).unwrap();
    assert_eq!(sol.status, Status::LocallyInfeasible);
    assert!(!sol.feasible && !sol.status.is_solved());
    assert_eq!(sol.status.name(), "locally_infeasible");
    // The nonlinear swing-up with too little time and torque.
    let sol = solve_scp(
        &pendulum(3.0, true, RK4),
        20,
        ball,
        &WarmStart::Naive,
        &ScpOptions::default(),
    )
    .unwrap();
    println!(
        "pendulum |u| <= 3, N = 20: {} at distance {:.3} after {} iterations",
        sol.status, sol.terminal_distance, sol.iterations
    );
    assert_eq!(sol.status, Status::LocallyInfeasible);
}

#[test]
fn oscillator_with_a_numerical_integrator_matches_the_qp_to_its_accuracy() {
    // The same linear system integrated by dopri5 (rtol 1e-10) or rk4 (4 sub-steps): SCP
    // linearises through the variational equations instead of the exact hold, and the
    // optimum differs from the exact-hold QP only by the integrator's error.
    let base = paper_problem();
    let ball = Terminal::goal_ball(base.goal_tol);
    let qp = solve_qp(&base, 18, ball, QpOptions::default()).unwrap();
    let j_qp = qp.cost.unwrap();
    for (integrator, tol) in [
        (
            IntegratorKind::Dopri5 {
                rtol: 1e-10,
                atol: 1e-10,
            },
            1e-7,
        ),
        (IntegratorKind::Rk4 { steps: 4 }, 1e-5),
    ] {
        let mut p = base.clone();
        p.integrator = integrator;
        let sol = solve_scp(&p, 18, ball, &WarmStart::Naive, &ScpOptions::default()).unwrap();
        let rel = (sol.cost - j_qp).abs() / j_qp;
        println!(
            "oscillator, {}: J = {:.10} vs QP {j_qp:.10} (rel {rel:.1e}), {} iterations",
            integrator.name(),
            sol.cost,
            sol.iterations
        );
        assert_eq!(sol.status, Status::Solved);
        assert!(!sol.exact_zoh);
        assert_resimulates_feasibly(&p, &sol);
        assert!(rel < tol);
    }
}

#[test]
fn results_and_warm_starts_serialise() {
    let p = paper_problem();
    let warm = WarmStart::Controls(wiggly_controls(18, 1.0));
    let text = serde_json::to_string(&warm).unwrap();
    let back: WarmStart<2, 1> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, warm);
    let naive: WarmStart<2, 1> = serde_json::from_str("\"naive\"").unwrap();
    assert_eq!(naive, WarmStart::Naive);
    let sol = solve_scp(&p, 18, Terminal::Exact, &warm, &ScpOptions::default()).unwrap();
    let json = serde_json::to_value(&sol).unwrap();
    assert_eq!(json["status"], "solved");
    assert_eq!(json["warm_start"], "controls");
    assert_eq!(json["controls"].as_array().unwrap().len(), 18);
    assert_eq!(
        serde_json::to_value(Status::LocallyInfeasible).unwrap(),
        "locally_infeasible"
    );
    let options: ScpOptions =
        serde_json::from_value(serde_json::to_value(ScpOptions::default()).unwrap()).unwrap();
    assert_eq!(options, ScpOptions::default());
}
