//! One-step integration of the cost-augmented state z = (x, s) with u held constant.
//!
//! Three methods: `dopri5` (ode_solvers' adaptive Dormand–Prince 5(4), the default), `rk4`
//! (classical fixed-step Runge–Kutta, `steps` sub-steps of h = dt / steps) and `exact` (the
//! closed-form zero-order hold x+ = A_d x + B_d u of a linear system, with the exact cost of
//! a constant control).
//!
//! `exact` and `rk4` allocate nothing: both work on fixed-size `SVector`s on the stack. `rk4`
//! is written here rather than taken from ode_solvers because every ode_solvers integration
//! allocates: the stepper is built per call and pushes each output point into its own `Vec`s,
//! and the cost-augmented state of NX + 1 entries has to be a heap `DVector` (generic code
//! cannot name `SVector<f64, { NX + 1 }>` on stable Rust). The nonlinear systems integrate
//! with `rk4` and the planners must not allocate per iteration (crates/ocp/tests/alloc.rs
//! checks that the step allocates nothing). The cost s is integrated alongside x: the
//! built-in running costs depend on u only, so s' is constant over a step and RK4 gives
//! s+ = s + h c(u) per sub-step exactly.
//!
//! `dopri5` still uses ode_solvers (it allocates; the `step` wrapper keeps that to the
//! minimum the crate allows: sparse output, one stored point per accepted sub-step).

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::cost::RunningCost;
use crate::system::System;

/// Which integrator to use, as written in a problem file's `[integrator]` table.
///
/// It is read through a private mirror of the table (`IntegratorTable`), so an unknown key
/// is refused whatever `kind` is (serde ignores the other keys of a unit variant of an
/// internally tagged enum).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "lowercase",
    deny_unknown_fields,
    from = "IntegratorTable"
)]
pub enum IntegratorKind {
    /// Adaptive Dormand–Prince 5(4) from ode_solvers.
    Dopri5 {
        /// Relative tolerance.
        #[serde(default = "default_rtol")]
        rtol: f64,
        /// Absolute tolerance.
        #[serde(default = "default_atol")]
        atol: f64,
    },
    /// Classical fixed-step RK4 (allocation-free), `steps` sub-steps per dt.
    Rk4 {
        /// Sub-steps per dt (>= 1).
        #[serde(default = "default_rk4_steps")]
        steps: u32,
    },
    /// Closed-form zero-order hold; linear systems only.
    Exact,
}

/// The `[integrator]` table as written: [`IntegratorKind`] with `exact` as a table with no
/// keys, so that every kind denies unknown keys.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
enum IntegratorTable {
    Dopri5 {
        #[serde(default = "default_rtol")]
        rtol: f64,
        #[serde(default = "default_atol")]
        atol: f64,
    },
    Rk4 {
        #[serde(default = "default_rk4_steps")]
        steps: u32,
    },
    Exact {},
}

impl From<IntegratorTable> for IntegratorKind {
    fn from(t: IntegratorTable) -> Self {
        match t {
            IntegratorTable::Dopri5 { rtol, atol } => Self::Dopri5 { rtol, atol },
            IntegratorTable::Rk4 { steps } => Self::Rk4 { steps },
            IntegratorTable::Exact {} => Self::Exact,
        }
    }
}

fn default_rtol() -> f64 {
    1e-8
}
fn default_atol() -> f64 {
    1e-10
}
fn default_rk4_steps() -> u32 {
    1
}

impl Default for IntegratorKind {
    fn default() -> Self {
        Self::Dopri5 {
            rtol: default_rtol(),
            atol: default_atol(),
        }
    }
}

impl IntegratorKind {
    /// The name used in problem files and reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Dopri5 { .. } => "dopri5",
            Self::Rk4 { .. } => "rk4",
            Self::Exact => "exact",
        }
    }
}

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrationFailure {
    /// The ODE solver reported an error.
    #[error("ODE solver failed: {0}")]
    Solver(String),
    /// The result contains NaN or infinity.
    #[error("integration produced a non-finite state")]
    NonFinite,
}

/// The exact zero-order-hold discretisation x_{k+1} = A_d x_k + B_d u_k of a linear system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroOrderHold<const NX: usize, const NU: usize> {
    /// A_d = e^{A dt}.
    pub ad: SMatrix<f64, NX, NX>,
    /// B_d = ∫_0^dt e^{A s} ds B.
    pub bd: SMatrix<f64, NX, NU>,
}

impl<const NX: usize, const NU: usize> ZeroOrderHold<NX, NU> {
    /// Discretise x' = A x + B u with step `dt` via the exponential of [[A, B], [0, 0]] dt.
    pub fn new(a: &SMatrix<f64, NX, NX>, b: &SMatrix<f64, NX, NU>, dt: f64) -> Self {
        let n = NX + NU;
        let mut m = DMatrix::<f64>::zeros(n, n);
        m.view_mut((0, 0), (NX, NX)).copy_from(a);
        m.view_mut((0, NX), (NX, NU)).copy_from(b);
        let e = (m * dt).exp();
        Self {
            ad: SMatrix::from_fn(|i, j| e[(i, j)]),
            bd: SMatrix::from_fn(|i, j| e[(i, NX + j)]),
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Method<const NX: usize, const NU: usize> {
    Dopri5 { rtol: f64, atol: f64 },
    Rk4 { steps: u32 },
    Exact(ZeroOrderHold<NX, NU>),
}

/// Integrates z = (x, s) over one fixed `dt` with the control held constant.
#[derive(Debug, Clone)]
pub struct Propagator<const NX: usize, const NU: usize, S: System<NX, NU>> {
    system: S,
    cost: RunningCost<NU>,
    dt: f64,
    method: Method<NX, NU>,
}

/// Error building a propagator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the `exact` integrator needs a linear system; `{0}` is not linear")]
pub struct NotLinear(pub &'static str);

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Propagator<NX, NU, S> {
    /// A propagator for `system` with running cost `cost`, step `dt` and method `kind`.
    pub fn new(
        system: S,
        cost: RunningCost<NU>,
        dt: f64,
        kind: IntegratorKind,
    ) -> Result<Self, NotLinear> {
        let method = match kind {
            IntegratorKind::Dopri5 { rtol, atol } => Method::Dopri5 { rtol, atol },
            IntegratorKind::Rk4 { steps } => Method::Rk4 { steps },
            IntegratorKind::Exact => {
                let lin = system.linear_form().ok_or(NotLinear(system.name()))?;
                if !cost.control_only() {
                    return Err(NotLinear(system.name()));
                }
                Method::Exact(ZeroOrderHold::new(&lin.a, &lin.b, dt))
            }
        };
        Ok(Self {
            system,
            cost,
            dt,
            method,
        })
    }

    /// The system being integrated.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The running cost.
    pub fn cost(&self) -> &RunningCost<NU> {
        &self.cost
    }

    /// The fixed step.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Which method this propagator uses.
    pub fn kind(&self) -> IntegratorKind {
        match self.method {
            Method::Dopri5 { rtol, atol } => IntegratorKind::Dopri5 { rtol, atol },
            Method::Rk4 { steps } => IntegratorKind::Rk4 { steps },
            Method::Exact(_) => IntegratorKind::Exact,
        }
    }

    /// (x, s) after one `dt` from (x, s) under constant `u`.
    pub fn step(
        &self,
        x: &SVector<f64, NX>,
        s: f64,
        u: &SVector<f64, NU>,
    ) -> Result<(SVector<f64, NX>, f64), IntegrationFailure> {
        let (x_new, s_new) = match &self.method {
            Method::Exact(zoh) => (zoh.ad * x + zoh.bd * u, s + self.cost.rate(u) * self.dt),
            Method::Dopri5 { rtol, atol } => {
                let ode = AugmentedOde::new(&self.system, &self.cost, *u, 1.0);
                // Sparse output: the last stored point is the accepted step that ends exactly at
                // dt (dense output would interpolate it). Other parameters are the defaults.
                let mut solver = ode_solvers::Dopri5::from_param(
                    ode,
                    0.0,
                    self.dt,
                    self.dt,
                    augmented(x, s),
                    *rtol,
                    *atol,
                    0.9,
                    0.04,
                    0.2,
                    10.0,
                    self.dt,
                    0.0,
                    100_000,
                    1000,
                    ode_solvers::OutputType::Sparse,
                );
                solver
                    .integrate()
                    .map_err(|e| IntegrationFailure::Solver(e.to_string()))?;
                split(solver.y_out().last())?
            }
            Method::Rk4 { steps } => self.rk4(x, s, u, *steps),
        };
        if x_new.iter().all(|v| v.is_finite()) && s_new.is_finite() {
            Ok((x_new, s_new))
        } else {
            Err(IntegrationFailure::NonFinite)
        }
    }

    /// `steps` classical RK4 sub-steps of h = dt / steps on x, with the cost s accumulated
    /// alongside (its rate depends on u only, so each sub-step adds exactly h c(u)).
    #[inline]
    fn rk4(
        &self,
        x: &SVector<f64, NX>,
        s: f64,
        u: &SVector<f64, NU>,
        steps: u32,
    ) -> (SVector<f64, NX>, f64) {
        let h = self.dt / f64::from(steps);
        let ds = h * self.cost.rate(u);
        let f = |x: &SVector<f64, NX>| self.system.dynamics(x, u);
        let mut x = *x;
        let mut s = s;
        for _ in 0..steps {
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (0.5 * h)));
            let k3 = f(&(x + k2 * (0.5 * h)));
            let k4 = f(&(x + k3 * h));
            x += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
            s += ds;
        }
        (x, s)
    }

    /// Re-simulate a control sequence from (x0, s0): the states x_0..x_N and costs s_0..s_N.
    pub fn rollout(
        &self,
        x0: &SVector<f64, NX>,
        controls: &[SVector<f64, NU>],
    ) -> Result<Vec<(SVector<f64, NX>, f64)>, IntegrationFailure> {
        let mut out = Vec::with_capacity(controls.len() + 1);
        let mut z = (*x0, 0.0);
        out.push(z);
        for u in controls {
            z = self.step(&z.0, z.1, u)?;
            out.push(z);
        }
        Ok(out)
    }
}

fn augmented<const NX: usize>(x: &SVector<f64, NX>, s: f64) -> DVector<f64> {
    DVector::from_fn(NX + 1, |i, _| if i < NX { x[i] } else { s })
}

fn split<const NX: usize>(
    z: Option<&DVector<f64>>,
) -> Result<(SVector<f64, NX>, f64), IntegrationFailure> {
    let z = z.ok_or_else(|| IntegrationFailure::Solver("no output".into()))?;
    Ok((SVector::from_fn(|i, _| z[i]), z[NX]))
}

/// dz/dt = scale * (f(x, u), c(x, u)) with u constant.
struct AugmentedOde<'a, const NX: usize, const NU: usize, S> {
    system: &'a S,
    cost: &'a RunningCost<NU>,
    u: SVector<f64, NU>,
    scale: f64,
}

impl<'a, const NX: usize, const NU: usize, S: System<NX, NU>> AugmentedOde<'a, NX, NU, S> {
    fn new(system: &'a S, cost: &'a RunningCost<NU>, u: SVector<f64, NU>, scale: f64) -> Self {
        Self {
            system,
            cost,
            u,
            scale,
        }
    }
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> ode_solvers::System<f64, DVector<f64>>
    for AugmentedOde<'_, NX, NU, S>
{
    fn system(&self, _t: f64, z: &DVector<f64>, dz: &mut DVector<f64>) {
        let x = SVector::<f64, NX>::from_fn(|i, _| z[i]);
        let f = self.system.dynamics(&x, &self.u);
        for i in 0..NX {
            dz[i] = self.scale * f[i];
        }
        dz[NX] = self.scale * self.cost.rate(&self.u);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::Oscillator;
    use nalgebra::{Vector1, Vector2};

    fn prop(kind: IntegratorKind, omega: f64) -> Propagator<2, 1, Oscillator> {
        Propagator::new(
            Oscillator { omega },
            RunningCost::control_energy(),
            0.1,
            kind,
        )
        .unwrap()
    }

    #[test]
    fn exact_matches_dopri5_over_one_dt() {
        let tight = IntegratorKind::Dopri5 {
            rtol: 1e-13,
            atol: 1e-13,
        };
        for omega in [0.0, 1.0, 2.5] {
            for (x, u) in [
                (Vector2::new(0.0, 0.0), 3.0),
                (Vector2::new(1.2, -0.7), -2.3),
                (Vector2::new(-1.9, 1.9), 0.5),
            ] {
                let u = Vector1::new(u);
                let (xe, se) = prop(IntegratorKind::Exact, omega)
                    .step(&x, 0.3, &u)
                    .unwrap();
                let (xd, sd) = prop(tight, omega).step(&x, 0.3, &u).unwrap();
                assert!((xe - xd).norm() < 1e-9, "omega {omega}: {xe} vs {xd}");
                assert!((se - sd).abs() < 1e-9, "cost {se} vs {sd}");
            }
        }
    }

    #[test]
    fn exact_double_integrator_closed_form() {
        // x1+ = x1 + x2 dt + u dt^2/2, x2+ = x2 + u dt, s+ = s + u^2 dt / 2.
        let p = prop(IntegratorKind::Exact, 0.0);
        let (x, s) = p
            .step(&Vector2::new(0.5, -1.0), 1.0, &Vector1::new(2.0))
            .unwrap();
        assert!((x[0] - (0.5 - 0.1 + 0.01)).abs() < 1e-15);
        assert!((x[1] - (-1.0 + 0.2)).abs() < 1e-15);
        assert!((s - (1.0 + 0.2)).abs() < 1e-15);
    }

    #[test]
    fn rk4_substeps_converge_to_exact() {
        let x = Vector2::new(1.0, 0.5);
        let u = Vector1::new(-1.5);
        let (xe, _) = prop(IntegratorKind::Exact, 1.0).step(&x, 0.0, &u).unwrap();
        let e1 = (prop(IntegratorKind::Rk4 { steps: 1 }, 1.0)
            .step(&x, 0.0, &u)
            .unwrap()
            .0
            - xe)
            .norm();
        let e2 = (prop(IntegratorKind::Rk4 { steps: 2 }, 1.0)
            .step(&x, 0.0, &u)
            .unwrap()
            .0
            - xe)
            .norm();
        assert!(e1 < 1e-6 && e1 > 0.0);
        // Fourth order: two half steps leave about 2 (h/2)^5 / h^5 = 1/16 of the error.
        assert!(e1 / e2 > 12.0, "ratio {}", e1 / e2);
    }
}
