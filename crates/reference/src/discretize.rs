//! Discrete-time linearisation of the one-step map x_{k+1} = F(x_k, u_k) of a problem.
//!
//! F is one `dt` of the problem's own integrator with u held constant (what the planners
//! integrate). Its Jacobians A = dF/dx and B = dF/du are computed by integrating the
//! variational equations
//!
//! Φ' = f_x(x, u) Φ, Φ(0) = I,    Γ' = f_x(x, u) Γ + f_u(x, u), Γ(0) = 0
//!
//! alongside the state with fixed-step classical RK4, the stage Jacobians evaluated at the
//! RK4 stage states. Runge–Kutta methods commute with differentiation, so with the `rk4`
//! integrator (same sub-steps) (Φ, Γ) is the exact derivative of the propagator's step, to
//! rounding; with `dopri5` it is the derivative of the flow to RK4 accuracy on
//! `dopri5_substeps` sub-steps. The continuous Jacobians f_x, f_u are the system's analytic
//! [`ocp::System::jacobians`] where it returns `Some`, else central finite differences of
//! [`ocp::System::dynamics`] ([`JacobianSource`]).
//!
//! For a linear system with the `exact` integrator, F is the exact zero-order hold and
//! (A, B) = (A_d, B_d) exactly, the matrices [`crate::solve_qp`] uses.

use nalgebra::{SMatrix, SVector};
use ocp::integrator::ZeroOrderHold;
use ocp::{IntegratorKind, Problem, System};
use serde::{Deserialize, Serialize};

use crate::error::ReferenceError;

/// Where the continuous-time Jacobians f_x, f_u come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JacobianSource {
    /// The system's analytic [`ocp::System::jacobians`] when it returns `Some`, else central
    /// finite differences of the dynamics.
    #[default]
    Analytic,
    /// Central finite differences of [`ocp::System::dynamics`], always.
    FiniteDifferences,
}

/// How the one-step Jacobians are obtained.
#[derive(Debug, Clone, Copy)]
enum Mode<const NX: usize, const NU: usize> {
    /// The exact zero-order hold of a linear system (`exact` integrator): constant A_d, B_d.
    Zoh(ZeroOrderHold<NX, NU>),
    /// RK4 on the variational equations, `substeps` sub-steps per dt.
    Variational { substeps: u32 },
}

/// The discrete Jacobians of a problem's one-step map.
#[derive(Debug, Clone)]
pub struct Linearizer<const NX: usize, const NU: usize, S: System<NX, NU>> {
    system: S,
    dt: f64,
    source: JacobianSource,
    mode: Mode<NX, NU>,
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Linearizer<NX, NU, S> {
    /// The linearizer of `problem`'s step: exact ZOH for `exact`, else variational RK4 with
    /// the integrator's own sub-steps (`rk4`) or `dopri5_substeps` (`dopri5`, >= 1).
    pub fn new(
        problem: &Problem<NX, NU, S>,
        source: JacobianSource,
        dopri5_substeps: u32,
    ) -> Result<Self, ReferenceError> {
        let mode = match problem.integrator {
            IntegratorKind::Exact => {
                let lin = problem
                    .system
                    .linear_form()
                    .ok_or(ReferenceError::NotLinear(problem.system.name()))?;
                Mode::Zoh(ZeroOrderHold::new(&lin.a, &lin.b, problem.dt))
            }
            IntegratorKind::Rk4 { steps } => Mode::Variational {
                substeps: steps.max(1),
            },
            IntegratorKind::Dopri5 { .. } => Mode::Variational {
                substeps: dopri5_substeps.max(1),
            },
        };
        Ok(Self {
            system: problem.system.clone(),
            dt: problem.dt,
            source,
            mode,
        })
    }

    /// Whether the Jacobians are the exact zero-order hold (constant in x and u).
    pub fn is_exact_zoh(&self) -> bool {
        matches!(self.mode, Mode::Zoh(_))
    }

    /// (A, B) = (dF/dx, dF/du) at (x, u).
    pub fn jacobians(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        match self.mode {
            Mode::Zoh(zoh) => (zoh.ad, zoh.bd),
            Mode::Variational { substeps } => {
                let (_, a, b) = variational_rk4(&self.system, self.source, x, u, self.dt, substeps);
                (a, b)
            }
        }
    }
}

/// The continuous-time Jacobians (f_x, f_u) at (x, u) from `source`.
pub fn continuous_jacobians<const NX: usize, const NU: usize, S: System<NX, NU>>(
    system: &S,
    source: JacobianSource,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    match source {
        JacobianSource::Analytic => system
            .jacobians(x, u)
            .unwrap_or_else(|| finite_difference_jacobians(system, x, u)),
        JacobianSource::FiniteDifferences => finite_difference_jacobians(system, x, u),
    }
}

/// Central finite differences of f with steps eps^(1/3) (1 + |x_i|) (truncation and rounding
/// errors both about 1e-10 relative for smooth f).
pub fn finite_difference_jacobians<const NX: usize, const NU: usize, S: System<NX, NU>>(
    system: &S,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let step = |v: f64| f64::EPSILON.cbrt() * (1.0 + v.abs());
    let mut fx = SMatrix::<f64, NX, NX>::zeros();
    for j in 0..NX {
        let h = step(x[j]);
        let (mut xp, mut xm) = (*x, *x);
        xp[j] += h;
        xm[j] -= h;
        let d = (system.dynamics(&xp, u) - system.dynamics(&xm, u)) / (xp[j] - xm[j]);
        fx.set_column(j, &d);
    }
    let mut fu = SMatrix::<f64, NX, NU>::zeros();
    for j in 0..NU {
        let h = step(u[j]);
        let (mut up, mut um) = (*u, *u);
        up[j] += h;
        um[j] -= h;
        let d = (system.dynamics(x, &up) - system.dynamics(x, &um)) / (up[j] - um[j]);
        fu.set_column(j, &d);
    }
    (fx, fu)
}

/// `substeps` classical RK4 steps of h = dt / substeps on (x, Φ, Γ): the state after dt and
/// the derivatives of that RK4 map, (x+, dx+/dx, dx+/du).
pub fn variational_rk4<const NX: usize, const NU: usize, S: System<NX, NU>>(
    system: &S,
    source: JacobianSource,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    dt: f64,
    substeps: u32,
) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let h = dt / f64::from(substeps.max(1));
    let mut x = *x;
    let mut phi = SMatrix::<f64, NX, NX>::identity();
    let mut gamma = SMatrix::<f64, NX, NU>::zeros();
    // The derivative of (x, Φ, Γ) at a stage point.
    let rate = |x: &SVector<f64, NX>, phi: &SMatrix<f64, NX, NX>, gamma: &SMatrix<f64, NX, NU>| {
        let (fx, fu) = continuous_jacobians(system, source, x, u);
        (system.dynamics(x, u), fx * phi, fx * gamma + fu)
    };
    for _ in 0..substeps.max(1) {
        let k1 = rate(&x, &phi, &gamma);
        let k2 = rate(
            &(x + k1.0 * (0.5 * h)),
            &(phi + k1.1 * (0.5 * h)),
            &(gamma + k1.2 * (0.5 * h)),
        );
        let k3 = rate(
            &(x + k2.0 * (0.5 * h)),
            &(phi + k2.1 * (0.5 * h)),
            &(gamma + k2.2 * (0.5 * h)),
        );
        let k4 = rate(&(x + k3.0 * h), &(phi + k3.1 * h), &(gamma + k3.2 * h));
        x += (k1.0 + (k2.0 + k3.0) * 2.0 + k4.0) * (h / 6.0);
        phi += (k1.1 + (k2.1 + k3.1) * 2.0 + k4.1) * (h / 6.0);
        gamma += (k1.2 + (k2.2 + k3.2) * 2.0 + k4.2) * (h / 6.0);
    }
    (x, phi, gamma)
}
