//! Webb & van den Berg's continuous-time steering ("Kinodynamic RRT*: asymptotically optimal
//! motion planning for robots with linear dynamics", ICRA 2013): the fixed-final-state,
//! free-final-time optimal transfer for J = ∫ (rho + 1/2 u^T R u) dt of x' = A x + B u.
//!
//! Over a horizon tau, with the Gramian W(tau) = ∫_0^tau e^{As} B R^-1 B^T e^{A^T s} ds and
//! d = x1 - e^{A tau} x0: lambda = W^-1 d, u(t) = R^-1 B^T e^{A^T (tau - t)} lambda,
//! J(tau) = rho tau + 1/2 d^T W^-1 d. Since dW/dtau = A W + W A^T + B R^-1 B^T and
//! dd/dtau = A d - A x1,
//!
//!   dJ/dtau = rho - lambda^T A x1 - 1/2 lambda^T B R^-1 B^T lambda,
//!
//! and the optimal arrival time tau* is its root at the minimum of J (Pontryagin's H = 0).
//!
//! This is the dt -> 0 limit of the tree's ZOH steering ([`super::zoh`]); it serves the
//! tests and the comparison of the two, not the planners (it allocates: matrix exponentials
//! on dynamic matrices).

use nalgebra::{DMatrix, SMatrix, SVector};
use ocp::{Problem, System};

use super::zoh::SteerError;

/// Horizons of the coarse grid that brackets tau* (geometric).
const GRID_POINTS: usize = 400;
/// Bisection steps on dJ/dtau within the bracket (the bracket shrinks to rounding).
const BISECTIONS: usize = 200;

/// The continuous steering of one linear system and cost.
#[derive(Debug, Clone)]
pub struct ContinuousSteering<const NX: usize, const NU: usize> {
    a: SMatrix<f64, NX, NX>,
    b: SMatrix<f64, NX, NU>,
    r_inv: SMatrix<f64, NU, NU>,
    rho: f64,
}

/// The optimal transfer over one horizon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousTransfer<const NX: usize> {
    /// The horizon tau.
    pub tau: f64,
    /// lambda = W(tau)^-1 d.
    pub lam: SVector<f64, NX>,
    /// 1/2 ∫ u^T R u dt = 1/2 d^T W^-1 d.
    pub energy: f64,
    /// energy + rho tau.
    pub cost: f64,
    /// dJ/dtau at tau.
    pub slope: f64,
}

impl<const NX: usize, const NU: usize> ContinuousSteering<NX, NU> {
    /// The steering of `problem`'s system and energy weights with time weight `rho`.
    pub fn new<S: System<NX, NU>>(
        problem: &Problem<NX, NU, S>,
        rho: f64,
    ) -> Result<Self, SteerError> {
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(SteerError::BadTimeWeight(rho));
        }
        let lin = problem
            .system
            .linear_form()
            .ok_or(SteerError::NotLinear(problem.system.name()))?;
        let r_inv =
            SMatrix::<f64, NU, NU>::from_diagonal(&problem.cost.energy_weights().map(|w| 1.0 / w));
        Ok(Self {
            a: lin.a,
            b: lin.b,
            r_inv,
            rho,
        })
    }

    /// e^{A tau} and W(tau) by Van Loan's block exponential of [[-A, M], [0, A^T]] tau.
    pub fn transition_and_gramian(&self, tau: f64) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NX>) {
        let m = self.b * self.r_inv * self.b.transpose();
        let mut c = DMatrix::<f64>::zeros(2 * NX, 2 * NX);
        for i in 0..NX {
            for j in 0..NX {
                c[(i, j)] = -self.a[(i, j)] * tau;
                c[(i, NX + j)] = m[(i, j)] * tau;
                c[(NX + i, NX + j)] = self.a[(j, i)] * tau;
            }
        }
        let e = c.exp();
        let f12 = SMatrix::<f64, NX, NX>::from_fn(|i, j| e[(i, NX + j)]);
        let f22 = SMatrix::<f64, NX, NX>::from_fn(|i, j| e[(NX + i, NX + j)]);
        let w = f22.transpose() * f12;
        (f22.transpose(), 0.5 * (w + w.transpose()))
    }

    /// The optimal transfer from `x0` to `x1` over exactly `tau` (`None` if W(tau) is
    /// singular).
    pub fn transfer_at(
        &self,
        x0: &SVector<f64, NX>,
        x1: &SVector<f64, NX>,
        tau: f64,
    ) -> Option<ContinuousTransfer<NX>> {
        let (phi, w) = self.transition_and_gramian(tau);
        let d = x1 - phi * x0;
        let lam = w.try_inverse()? * d;
        let energy = 0.5 * d.dot(&lam);
        let m = self.b * self.r_inv * self.b.transpose();
        let slope = self.rho - lam.dot(&(self.a * x1)) - 0.5 * lam.dot(&(m * lam));
        Some(ContinuousTransfer {
            tau,
            lam,
            energy,
            cost: energy + self.rho * tau,
            slope,
        })
    }

    /// The optimal arrival time tau* in (0, `tau_max`] and its transfer: the best of a
    /// geometric grid from `tau_max` / 1000 to `tau_max`, refined by bisection on the sign
    /// of dJ/dtau between its neighbours. `None` if no grid horizon is regular. With rho = 0
    /// the minimiser is `tau_max` itself (J falls with tau).
    pub fn optimal(
        &self,
        x0: &SVector<f64, NX>,
        x1: &SVector<f64, NX>,
        tau_max: f64,
    ) -> Option<ContinuousTransfer<NX>> {
        let lo = tau_max * 1e-3;
        let ratio = (tau_max / lo).powf(1.0 / (GRID_POINTS - 1) as f64);
        let grid: Vec<f64> = (0..GRID_POINTS)
            .map(|k| {
                if k + 1 == GRID_POINTS {
                    tau_max
                } else {
                    lo * ratio.powi(k as i32)
                }
            })
            .collect();
        let costs: Vec<f64> = grid
            .iter()
            .map(|&t| {
                self.transfer_at(x0, x1, t)
                    .map_or(f64::INFINITY, |tr| tr.cost)
            })
            .collect();
        let k = (0..GRID_POINTS).min_by(|&i, &j| costs[i].total_cmp(&costs[j]))?;
        if !costs[k].is_finite() {
            return None;
        }
        let (mut a, mut b) = (
            grid[k.saturating_sub(1)],
            grid[(k + 1).min(GRID_POINTS - 1)],
        );
        let slope = |t: f64| self.transfer_at(x0, x1, t).map_or(f64::NAN, |tr| tr.slope);
        if slope(b) <= 0.0 {
            // J still falls at the bracket's right end: tau_max (the energy-only case).
            return self.transfer_at(x0, x1, b);
        }
        let sa = slope(a);
        if sa.is_nan() || sa >= 0.0 {
            return self.transfer_at(x0, x1, grid[k]);
        }
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                break;
            }
            if slope(mid) < 0.0 {
                a = mid;
            } else {
                b = mid;
            }
        }
        let (ta, tb) = (self.transfer_at(x0, x1, a)?, self.transfer_at(x0, x1, b)?);
        Some(if ta.slope.abs() <= tb.slope.abs() {
            ta
        } else {
            tb
        })
    }

    /// u(t) = R^-1 B^T e^{A^T (tau - t)} lambda of `transfer`.
    pub fn control(&self, transfer: &ContinuousTransfer<NX>, t: f64) -> SVector<f64, NU> {
        let (phi, _) = self.transition_and_gramian(transfer.tau - t);
        self.r_inv * self.b.transpose() * phi.transpose() * transfer.lam
    }
}
