//! Shared helpers of the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::{Vector1, Vector2};
use ocp::{BoxBounds, IntegratorKind, Oscillator, Problem, RunningCost};

/// The paper's problem, read from problems/oscillator.toml.
pub fn paper_problem() -> Problem<2, 1, Oscillator> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../problems/oscillator.toml");
    let def = ocp::load_problem(&path).expect("problems/oscillator.toml loads");
    let ocp::AnyProblem::Oscillator(p) = def.problem else {
        panic!("problems/oscillator.toml is not an oscillator problem")
    };
    p
}

/// An oscillator problem with the given data (state box [-10, 10]^2 unless changed).
pub fn oscillator(
    omega: f64,
    x0: [f64; 2],
    goal: [f64; 2],
    u_max: f64,
    dt: f64,
) -> Problem<2, 1, Oscillator> {
    Problem {
        system: Oscillator { omega },
        cost: RunningCost::control_energy(),
        x0: Vector2::from(x0),
        goal: Vector2::from(goal),
        goal_tol: 0.1,
        state_box: BoxBounds::new(Vector2::repeat(-10.0), Vector2::repeat(10.0)),
        control_box: BoxBounds::new(Vector1::new(-u_max), Vector1::new(u_max)),
        dt,
        t_max: 100.0,
        integrator: IntegratorKind::Exact,
        obstacles: Default::default(),
    }
}

/// Integrate x' = A x + B u(t), s' = r/2 u(t)^2 with dopri5 (rtol = atol = 1e-13), piecewise
/// between the control's switch times (where u has a kink): (x(T), J).
pub fn dopri5_replay(omega: f64, sol: &reference::PmpSolution) -> (Vector2<f64>, f64) {
    struct Ode<'a> {
        omega: f64,
        sol: &'a reference::PmpSolution,
    }
    impl ode_solvers::System<f64, nalgebra::Vector3<f64>> for Ode<'_> {
        fn system(&self, t: f64, y: &nalgebra::Vector3<f64>, dy: &mut nalgebra::Vector3<f64>) {
            let u = self.sol.control(t).expect("solved")[0];
            dy[0] = y[1];
            dy[1] = -self.omega * self.omega * y[0] + u;
            dy[2] = 0.5 * u * u;
        }
    }
    let mut knots = vec![0.0];
    knots.extend(&sol.switch_times);
    knots.push(sol.horizon);
    let mut y = nalgebra::Vector3::new(sol.x0[0], sol.x0[1], 0.0);
    for w in knots.windows(2) {
        if w[1] <= w[0] {
            continue;
        }
        let mut solver =
            ode_solvers::Dopri5::new(Ode { omega, sol }, w[0], w[1], w[1] - w[0], y, 1e-13, 1e-13);
        solver.set_output(ode_solvers::OutputType::Sparse);
        solver.integrate().expect("dopri5 integrates");
        y = *solver.y_out().last().expect("output");
    }
    (Vector2::new(y[0], y[1]), y[2])
}
