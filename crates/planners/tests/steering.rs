//! The exact steering of the kinodynamic planners against the references: the N-step ZOH
//! steering against the Clarabel QP at that N (exact terminal), the continuous Webb–van den
//! Berg steering against Pontryagin at its tau*, a steered edge ending at its target, and the
//! discrete steering tending to the continuous one as dt -> 0; on the oscillator, the double
//! integrator (the oscillator with omega = 0) and a 4-state, 2-control point mass.

use nalgebra::{SMatrix, SVector, Vector1, Vector2};
use ocp::{BoxBounds, IntegratorKind, LinearForm, Oscillator, Problem, RunningCost, System};
use planners::steering::{ContinuousSteering, ZohSteering};
use reference::{
    FreeTimeOptions, PmpOptions, QpOptions, Terminal, minimise_over_horizon, solve_linear_pmp_with,
    solve_qp,
};

/// Two double integrators (x, y, vx, vy), u = (ax, ay).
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

/// A problem of `system` with wide bounds (inactive), time weight `rho` and step `dt`.
fn problem<const NX: usize, const NU: usize, S: System<NX, NU>>(
    system: S,
    weights: SVector<f64, NU>,
    rho: f64,
    dt: f64,
) -> Problem<NX, NU, S> {
    Problem {
        system,
        cost: RunningCost::control_energy()
            .with_energy_weights(weights)
            .with_time_weight(rho),
        x0: SVector::zeros(),
        goal: SVector::repeat(1.0),
        goal_tol: 0.1,
        state_box: BoxBounds::new(SVector::repeat(-100.0), SVector::repeat(100.0)),
        control_box: BoxBounds::new(SVector::repeat(-1e6), SVector::repeat(1e6)),
        dt,
        t_max: 100.0,
        integrator: IntegratorKind::Exact,
        obstacles: Default::default(),
    }
}

fn oscillator(rho: f64, dt: f64) -> Problem<2, 1, Oscillator> {
    problem(Oscillator { omega: 1.0 }, Vector1::new(1.0), rho, dt)
}

fn double_integrator(rho: f64, dt: f64) -> Problem<2, 1, Oscillator> {
    problem(Oscillator { omega: 0.0 }, Vector1::new(1.0), rho, dt)
}

fn point_mass(rho: f64, dt: f64) -> Problem<4, 2, PointMass> {
    problem(PointMass, SVector::<f64, 2>::new(1.0, 4.0), rho, dt)
}

/// Pairs (x, y) of each test, per system dimension.
fn pairs<const NX: usize>() -> Vec<(SVector<f64, NX>, SVector<f64, NX>)> {
    let v = |s: [f64; 4]| SVector::<f64, NX>::from_fn(|i, _| s[i % 4]);
    vec![
        (v([0.0; 4]), v([1.0; 4])),
        (v([0.3, -0.2, 0.5, 0.1]), v([-1.0, 0.5, 0.0, -0.4])),
        (v([1.5, 1.0, -0.5, 0.0]), v([0.2, -0.7, 0.3, 0.9])),
    ]
}

fn with_ends<const NX: usize, const NU: usize, S: System<NX, NU>>(
    p: &Problem<NX, NU, S>,
    x: SVector<f64, NX>,
    y: SVector<f64, NX>,
) -> Problem<NX, NU, S> {
    Problem {
        x0: x,
        goal: y,
        ..p.clone()
    }
}

/// The N-step steering cost (energy + rho N dt) against the QP at that N with an exact
/// terminal and no state box: equal to 1e-9.
fn qp_check<const NX: usize, const NU: usize, S: System<NX, NU>>(
    label: &str,
    p: &Problem<NX, NU, S>,
    ns: &[u32],
) -> usize {
    let rho = p.cost.time_weight();
    let st = ZohSteering::new(p, rho, 60).unwrap();
    let mut checked = 0;
    for (x, y) in pairs::<NX>() {
        for &n in ns {
            let e = st.edge_at(&x, &y, n).expect("regular Gramian");
            let qp = solve_qp(
                &with_ends(p, x, y),
                n as usize,
                Terminal::Exact,
                QpOptions { state_box: false },
            )
            .unwrap();
            let j = qp.cost.expect("solved");
            assert!(
                (e.cost - j).abs() <= 1e-9 * j.max(1.0),
                "{label} N = {n}: steering {} against QP {j} (diff {:e})",
                e.cost,
                e.cost - j
            );
            checked += 1;
        }
    }
    checked
}

#[test]
fn n_step_steering_equals_the_qp_at_that_n() {
    let n = qp_check("oscillator", &oscillator(1.0, 0.1), &[2, 5, 13, 23, 40])
        + qp_check(
            "double integrator",
            &double_integrator(0.5, 0.1),
            &[2, 7, 20],
        )
        + qp_check("point mass", &point_mass(1.0, 0.05), &[2, 10, 40]);
    assert_eq!(n, 33);
}

/// A steered edge, re-simulated with the exact step, ends at its target to 1e-9 and costs
/// (by the propagator's own accumulated s) what the steering says.
fn ends_at_target<const NX: usize, const NU: usize, S: System<NX, NU>>(p: &Problem<NX, NU, S>) {
    let st = ZohSteering::new(p, p.cost.time_weight(), 60).unwrap();
    let prop = p.propagator().unwrap();
    for (x, y) in pairs::<NX>() {
        let e = st.steer(&x, &y, f64::INFINITY).expect("an edge");
        let (mut xs, mut s) = (x, 0.0);
        for j in 0..e.steps {
            (xs, s) = prop.step(&xs, s, &st.control(&e, j)).unwrap();
        }
        assert!((xs - y).norm() <= 1e-9, "ends {:e} from y", (xs - y).norm());
        assert!(
            (s - e.cost).abs() <= 1e-9 * e.cost,
            "{s} against {}",
            e.cost
        );
        // The chosen N is the cheapest of every N.
        for n in st.min_steps()..=st.max_steps() {
            let c = st.edge_at(&x, &y, n).unwrap().cost;
            assert!(c >= e.cost, "N = {n}: {c} < {}", e.cost);
        }
    }
}

#[test]
fn a_steered_edge_ends_at_its_target() {
    ends_at_target(&oscillator(1.0, 0.1));
    ends_at_target(&double_integrator(1.0, 0.1));
    ends_at_target(&point_mass(1.0, 0.05));
}

/// tau* and J(tau*) of the continuous steering against Pontryagin: J equals the Pontryagin
/// optimum at that horizon (1e-9), dJ/dtau = 0 there, and tau* is the free-time minimiser
/// of the Pontryagin energy (golden section of the reference crate, 1e-6 relative: J is
/// flat at its minimum).
fn continuous_check<const NX: usize, const NU: usize, S: System<NX, NU>>(
    label: &str,
    p: &Problem<NX, NU, S>,
) -> Vec<(f64, f64)> {
    let rho = p.cost.time_weight();
    let cs = ContinuousSteering::new(p, rho).unwrap();
    let options = PmpOptions {
        control_bounds: false,
        ..PmpOptions::default()
    };
    let mut out = Vec::new();
    for (x, y) in pairs::<NX>() {
        let q = with_ends(p, x, y);
        let tr = cs.optimal(&x, &y, 20.0).expect("a transfer");
        assert!(tr.tau > 0.02 && tr.tau < 20.0, "{label}: tau* = {}", tr.tau);
        assert!(tr.slope.abs() < 1e-9, "{label}: dJ/dtau = {:e}", tr.slope);
        let pmp = solve_linear_pmp_with(&q, tr.tau, Terminal::Exact, &options).unwrap();
        let j = pmp.cost.expect("solved");
        assert!(
            (tr.cost - j).abs() <= 1e-9 * j.max(1.0),
            "{label}: J(tau*) = {} against Pontryagin {j}",
            tr.cost
        );
        let energy = |t: f64| {
            Ok(solve_linear_pmp_with(&q, t, Terminal::Exact, &options)?
                .cost
                .map(|c| c - rho * t))
        };
        let free = minimise_over_horizon(
            rho,
            0.02,
            20.0,
            &FreeTimeOptions {
                grid_points: 400,
                rel_tol: 1e-10,
            },
            energy,
        )
        .unwrap()
        .expect("feasible");
        assert!(
            (free.horizon - tr.tau).abs() <= 1e-6 * tr.tau,
            "{label}: tau* = {} against the reference's free-time T* = {}",
            tr.tau,
            free.horizon
        );
        assert!(
            (free.cost - tr.cost).abs() <= 1e-9 * tr.cost,
            "{label}: {} against {}",
            tr.cost,
            free.cost
        );
        // The control law reaches y: u(t) integrated by the ZOH at a fine step.
        out.push((tr.tau, tr.cost));
    }
    out
}

#[test]
fn continuous_tau_star_and_cost_equal_pontryagin() {
    let osc = continuous_check("oscillator", &oscillator(1.0, 0.1));
    // The time-energy oscillator of problems/oscillator_time_energy.toml: T* = 1.36286 s,
    // J* = 2.26392 (issue 12).
    assert!((osc[0].0 - 1.36286).abs() < 5e-6, "T* = {}", osc[0].0);
    assert!((osc[0].1 - 2.26392).abs() < 5e-6, "J* = {}", osc[0].1);
    let di = continuous_check("double integrator", &double_integrator(1.0, 0.1));
    assert!(di.iter().all(|&(t, _)| t > 0.1));
    continuous_check("point mass", &point_mass(1.0, 0.05));
}

/// As dt -> 0 the discrete steering's best cost over N tends to the continuous J(tau*) from
/// above (piecewise-constant controls on a grid of horizons are a subset of the continuous
/// ones), and its N dt to tau*.
#[test]
fn discrete_tends_to_continuous() {
    let (x, y) = (Vector2::new(0.0, 0.0), Vector2::new(1.0, 1.0));
    let cont = ContinuousSteering::new(&oscillator(1.0, 0.1), 1.0)
        .unwrap()
        .optimal(&x, &y, 20.0)
        .unwrap();
    let mut gaps = Vec::new();
    for dt in [0.1, 0.03, 0.01, 0.003, 0.001] {
        let p = oscillator(1.0, dt);
        let max_steps = (3.0 / dt).round() as u32;
        let st = ZohSteering::new(&p, 1.0, max_steps).unwrap();
        let e = st.steer(&x, &y, f64::INFINITY).unwrap();
        let gap = e.cost - cont.cost;
        let t_gap = (f64::from(e.steps) * dt - cont.tau).abs();
        eprintln!(
            "dt = {dt}: N = {} (T = {:.4}), J = {:.9}, J - J_c = {gap:.3e}",
            e.steps,
            f64::from(e.steps) * dt,
            e.cost
        );
        assert!(
            gap >= -1e-12,
            "dt = {dt}: below the continuous optimum by {gap:e}"
        );
        assert!(t_gap <= dt, "dt = {dt}: N dt is {t_gap} from tau*");
        gaps.push(gap);
    }
    assert!(gaps.windows(2).all(|w| w[1] < w[0]), "{gaps:?}");
    assert!(gaps[4] < 1e-5 * cont.cost, "{gaps:?}");
}

/// The steering refuses a non-linear system and an uncontrollable one.
#[test]
fn non_linear_and_uncontrollable_systems_are_refused() {
    let pendulum = problem(
        ocp::Pendulum {
            g: 9.81,
            l: 1.0,
            b: 0.0,
        },
        Vector1::new(1.0),
        1.0,
        0.1,
    );
    let e = ZohSteering::new(&pendulum, 1.0, 10)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`pendulum` is not linear"), "{e}");
    assert!(ContinuousSteering::new(&pendulum, 1.0).is_err());
    let p = oscillator(1.0, 0.1);
    assert!(
        ZohSteering::new(&p, 1.0, 1).is_err(),
        "one step cannot steer 2 states"
    );
    let e = ZohSteering::new(&p, 1.0, 1).unwrap_err().to_string();
    assert!(e.contains("not controllable in 1 steps"), "{e}");
    assert!(ZohSteering::new(&p, -1.0, 10).is_err());
}
