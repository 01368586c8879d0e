//! Shooting on the terminal costate when the control bound is active.
//!
//! The control u = sat(g(T-t)^T λ / r) is fixed by the two costate parameters λ. The map
//! λ -> ∫ g u ds =: R(λ) is the gradient of the convex conjugate Φ(λ) of the cost (see
//! [`CostateControl::conjugate`]) with Jacobian the Gramian over the unsaturated pieces, so the
//! shooting equations are the optimality conditions of a smooth convex function of two
//! variables, the negated Lagrange dual:
//!
//! - exact hit: ψ(λ) = Φ(λ) - λ^T d, ∇ψ = x(T) - x_goal;
//! - goal ball: ψ(λ) = Φ(λ) - λ^T d + tol ||λ||, ∇ψ = x(T) - x_goal + tol λ/||λ||
//!   (x(T) on the sphere, the costate pointing from x(T) to the goal);
//!
//! with d = x_goal - e^{AT} x0. A damped (Levenberg-regularised) Newton method with an Armijo
//! line search on ψ converges from any start; several starts are tried all the same. When the
//! goal set is out of reach in time T, ψ is unbounded below and λ runs off to infinity along a
//! direction λ̂ that separates the goal set from the reachable set: λ̂^T d - tol > σ(λ̂), with
//! σ the reachable set's support function. That inequality, checked at every iterate, is the
//! certificate behind [`Status::Infeasible`].

use nalgebra::{Matrix2, Vector2};

use crate::costate_control::{CostateControl, support};
use crate::status::Status;
use crate::terminal::Terminal;

/// Settings of the shooting method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootingSettings {
    /// Newton iterations per start.
    pub max_iter: usize,
    /// Converged when ||∇ψ|| (the terminal miss) <= this times max(1, ||d||).
    pub tolerance: f64,
}

impl Default for ShootingSettings {
    fn default() -> Self {
        Self {
            max_iter: 200,
            tolerance: 1e-12,
        }
    }
}

/// The data of an oscillator transfer with bounded control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundedTransfer {
    /// Angular frequency w.
    pub omega: f64,
    /// Cost weight r.
    pub weight: f64,
    /// Control bounds (u_min, u_max).
    pub bounds: (f64, f64),
    /// Horizon T.
    pub horizon: f64,
    /// d = x_goal - e^{AT} x0.
    pub d: Vector2<f64>,
    /// The terminal condition.
    pub terminal: Terminal,
}

/// What shooting found.
#[derive(Debug, Clone, PartialEq)]
pub struct ShootingOutcome {
    /// Solved, infeasible (with a certificate) or not converged.
    pub status: Status,
    /// The optimal control law, when solved.
    pub law: Option<CostateControl>,
    /// Newton iterations over all starts.
    pub iterations: usize,
    /// Starts tried.
    pub starts: usize,
    /// A separating direction λ̂ and its margin λ̂^T d - tol - σ(λ̂) > 0, when infeasible.
    pub certificate: Option<(Vector2<f64>, f64)>,
}

impl BoundedTransfer {
    fn law(&self, lambda: Vector2<f64>) -> CostateControl {
        CostateControl::new(self.omega, self.weight, self.bounds, self.horizon, lambda)
    }

    /// ψ, ∇ψ and the Hessian at λ.
    fn evaluate(&self, lambda: &Vector2<f64>) -> (f64, Vector2<f64>, Matrix2<f64>) {
        let law = self.law(*lambda);
        let mut psi = law.conjugate() - lambda.dot(&self.d);
        let mut grad = law.response() - self.d;
        let mut hess = law.free_gramian();
        let tol = self.terminal.radius();
        let n = lambda.norm();
        if tol > 0.0 && n > 0.0 {
            let dir = lambda / n;
            psi += tol * n;
            grad += tol * dir;
            hess += (Matrix2::identity() - dir * dir.transpose()) * (tol / n);
        }
        (psi, grad, hess)
    }

    /// λ̂ = λ/||λ|| with its margin λ̂^T d - tol - σ(λ̂), if positive.
    fn certificate(&self, lambda: &Vector2<f64>) -> Option<(Vector2<f64>, f64)> {
        let n = lambda.norm();
        if !(n > 0.0 && n.is_finite()) {
            return None;
        }
        let dir = lambda / n;
        let margin = dir.dot(&self.d)
            - self.terminal.radius()
            - support(self.omega, self.horizon, self.bounds, &dir);
        (margin > 1e-12 * self.d.norm().max(1.0)).then_some((dir, margin))
    }

    /// Solve by damped Newton from each of `starts` in turn until one converges.
    pub fn solve(&self, starts: &[Vector2<f64>], settings: &ShootingSettings) -> ShootingOutcome {
        let mut out = ShootingOutcome {
            status: Status::NotConverged,
            law: None,
            iterations: 0,
            starts: 0,
            certificate: None,
        };
        // The ball's dual is not differentiable at λ = 0; λ = 0 is optimal iff the control
        // sat(0) alone ends inside the ball.
        if let Terminal::Ball { tol } = self.terminal {
            let zero = self.law(Vector2::zeros());
            if (zero.response() - self.d).norm() <= tol {
                out.status = Status::Solved;
                out.law = Some(zero);
                return out;
            }
        }
        let tol_conv = settings.tolerance * self.d.norm().max(1.0);
        for start in starts {
            out.starts += 1;
            let mut lambda = *start;
            if self.terminal.radius() > 0.0 && lambda.norm() == 0.0 {
                lambda = self.d;
            }
            let mut reg = 1e-6;
            for _ in 0..settings.max_iter {
                out.iterations += 1;
                let (psi, grad, hess) = self.evaluate(&lambda);
                if grad.norm() <= tol_conv {
                    out.status = Status::Solved;
                    out.law = Some(self.law(lambda));
                    return out;
                }
                if let Some(cert) = self.certificate(&lambda) {
                    out.status = Status::Infeasible;
                    out.certificate = Some(cert);
                    return out;
                }
                let delta = reg * grad.norm() + 1e-14 * hess.trace();
                let Some(step) = (hess + Matrix2::identity() * delta)
                    .try_inverse()
                    .map(|m| -(m * grad))
                else {
                    break;
                };
                let slope = grad.dot(&step);
                let mut alpha = 1.0;
                let mut accepted = None;
                for _ in 0..60 {
                    let trial = lambda + step * alpha;
                    let (psi_t, grad_t, _) = self.evaluate(&trial);
                    if psi_t <= psi + 1e-4 * alpha * slope
                        || (alpha == 1.0 && grad_t.norm() < 0.5 * grad.norm())
                    {
                        accepted = Some(trial);
                        break;
                    }
                    alpha *= 0.5;
                }
                match accepted {
                    Some(next) => {
                        lambda = next;
                        reg = if alpha == 1.0 {
                            (reg * 0.1).max(1e-12)
                        } else {
                            (reg * 10.0).min(1e6)
                        };
                    }
                    None => break,
                }
            }
        }
        out
    }
}
