//! The minimum-energy transfer of a linear map, given its Gramian: the shared core of the
//! closed-form Pontryagin reference and of the discrete horizon search.
//!
//! For a linear map u -> G u (continuous time: u -> ∫ e^{A(T-t)} B u dt; discrete time:
//! (u_0..u_{N-1}) -> Σ A_d^{N-1-k} B_d u_k) and the cost 1/2 ||u||_R^2, the Gramian is
//! W = G R^{-1} G^T and the optimal control is u = R^{-1} G^T λ for a multiplier λ:
//!
//! - exact hit G u = d: λ = W^{-1} d, J* = 1/2 d^T W^{-1} d;
//! - goal ball ||G u - d|| <= tol: J* = 0 if ||d|| <= tol, else λ = (I/μ + W)^{-1} d with
//!   the Lagrange multiplier μ > 0 the root of the 1-D secular equation
//!   ||(I + μ W)^{-1} d|| = tol (the left side decreases in μ), solved by bisection in log μ.
//!
//! W is diagonalised once (W = Q Λ Q^T), so each evaluation of the secular equation is O(NX).
//! Directions with eigenvalue below [`NULL_EIGENVALUE`] times the largest count as
//! unreachable: an exact hit needs the component of d along them below
//! [`EXACT_TOLERANCE`] (relative); the ball needs their part of d inside the ball.

use nalgebra::{DMatrix, SMatrix, SVector};

use crate::terminal::Terminal;

/// Eigenvalues of W below this fraction of the largest are treated as zero.
pub const NULL_EIGENVALUE: f64 = 1e-13;
/// An exact hit is possible when the unreachable part of d is below this times max(1, ||d||).
pub const EXACT_TOLERANCE: f64 = 1e-9;

/// The optimum of a minimum-energy transfer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinEnergy<const NX: usize> {
    /// The multiplier λ; the optimal control is u = R^{-1} G^T λ.
    pub lambda: SVector<f64, NX>,
    /// J* = 1/2 λ^T W λ.
    pub cost: f64,
    /// G u* - d: zero for the exact hit, of norm tol (or less) for the ball.
    pub miss: SVector<f64, NX>,
    /// The ball's Lagrange multiplier μ (infinite for the exact hit, 0 if u = 0 suffices).
    pub mu: f64,
}

/// The minimum-energy transfer onto d (exact) or into the ball of radius tol around d;
/// `None` when d (or the ball) is out of reach of the map.
pub fn min_energy<const NX: usize>(
    w: &SMatrix<f64, NX, NX>,
    d: &SVector<f64, NX>,
    terminal: Terminal,
) -> Option<MinEnergy<NX>> {
    let tol = terminal.radius();
    if tol > 0.0 && d.norm() <= tol {
        return Some(MinEnergy {
            lambda: SVector::zeros(),
            cost: 0.0,
            miss: -d,
            mu: 0.0,
        });
    }
    let sym = DMatrix::from_fn(NX, NX, |i, j| 0.5 * (w[(i, j)] + w[(j, i)]));
    let eig = sym.symmetric_eigen();
    let lmax = eig.eigenvalues.iter().fold(0.0_f64, |m, &l| m.max(l));
    if !(lmax.is_finite() && lmax > 0.0) {
        return None;
    }
    let q = SMatrix::<f64, NX, NX>::from_fn(|i, j| eig.eigenvectors[(i, j)]);
    let ev = SVector::<f64, NX>::from_fn(|i, _| eig.eigenvalues[i]);
    let c = q.transpose() * d;
    let null = |i: usize| ev[i] <= NULL_EIGENVALUE * lmax;
    let null_sq: f64 = (0..NX).filter(|&i| null(i)).map(|i| c[i] * c[i]).sum();

    // λ and the miss in the eigenbasis for a given μ (μ = ∞: the exact hit).
    let at = |mu: f64| -> (SVector<f64, NX>, SVector<f64, NX>) {
        let mut lam = SVector::<f64, NX>::zeros();
        let mut miss = SVector::<f64, NX>::zeros();
        for i in 0..NX {
            if null(i) {
                miss[i] = -c[i];
            } else if mu.is_infinite() {
                lam[i] = c[i] / ev[i];
            } else {
                lam[i] = mu * c[i] / (1.0 + mu * ev[i]);
                miss[i] = -c[i] / (1.0 + mu * ev[i]);
            }
        }
        (lam, miss)
    };

    let mu = match terminal {
        Terminal::Exact => {
            if null_sq.sqrt() > EXACT_TOLERANCE * d.norm().max(1.0) {
                return None;
            }
            f64::INFINITY
        }
        Terminal::Ball { tol } => {
            if null_sq > tol * tol {
                return None;
            }
            let excess = |mu: f64| at(mu).1.norm_squared() - tol * tol;
            solve_secular(excess, 1.0 / lmax)
        }
    };
    let (lam_e, miss_e) = at(mu);
    let cost = 0.5 * (0..NX).map(|i| ev[i] * lam_e[i] * lam_e[i]).sum::<f64>();
    Some(MinEnergy {
        lambda: q * lam_e,
        cost,
        miss: q * miss_e,
        mu,
    })
}

/// The root μ > 0 of the decreasing function `excess` (positive at 0+), by bisection in
/// log μ from the scale `mu0`; infinity when `excess` stays >= 0 up to 1e300.
fn solve_secular(excess: impl Fn(f64) -> f64, mu0: f64) -> f64 {
    let mut lo = mu0;
    let mut guard = 0;
    while excess(lo) <= 0.0 && guard < 200 {
        lo /= 16.0;
        guard += 1;
    }
    let mut hi = mu0;
    while excess(hi) >= 0.0 {
        hi *= 16.0;
        if hi > 1e300 {
            return f64::INFINITY;
        }
    }
    lo = lo.min(hi);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if !(mid > lo && mid < hi) {
            break;
        }
        if excess(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi / lo - 1.0 < 1e-15 {
            break;
        }
    }
    (lo * hi).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn exact_hit_is_the_gramian_quadratic_form() {
        let w = Matrix2::new(2.0, 0.5, 0.5, 1.0);
        let d = Vector2::new(1.0, -2.0);
        let m = min_energy(&w, &d, Terminal::Exact).unwrap();
        let want = 0.5 * d.dot(&(w.try_inverse().unwrap() * d));
        assert!((m.cost - want).abs() < 1e-14 * want);
        assert!((w * m.lambda - d).norm() < 1e-13);
    }

    #[test]
    fn ball_miss_has_the_radius_and_satisfies_kkt() {
        let w = Matrix2::new(2.0, 0.5, 0.5, 1.0);
        let d = Vector2::new(1.0, -2.0);
        let m = min_energy(&w, &d, Terminal::Ball { tol: 0.3 }).unwrap();
        assert!((m.miss.norm() - 0.3).abs() < 1e-12);
        // G u - d = W λ - d is the miss; λ is parallel to -miss (λ = -μ miss).
        assert!((w * m.lambda - d - m.miss).norm() < 1e-12);
        assert!((m.lambda + m.mu * m.miss).norm() < 1e-10 * m.lambda.norm());
        // Brute force over the circle of terminal misses e: J(e) = 1/2 (d+e)^T W^{-1} (d+e).
        let wi = w.try_inverse().unwrap();
        let best = (0..100_000)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 100_000.0;
                let v = d + 0.3 * Vector2::new(a.cos(), a.sin());
                0.5 * v.dot(&(wi * v))
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            m.cost <= best + 1e-12 && best - m.cost < 1e-8,
            "{} vs {best}",
            m.cost
        );
    }

    #[test]
    fn rank_deficient_gramian() {
        // W = b b^T: only the direction b is reachable.
        let b = Vector2::new(0.6, 0.8);
        let w = b * b.transpose();
        assert!(min_energy(&w, &Vector2::new(1.0, 0.0), Terminal::Exact).is_none());
        let d = 2.0 * b;
        let m = min_energy(&w, &d, Terminal::Exact).unwrap();
        assert!((m.cost - 0.5 * 4.0).abs() < 1e-9);
        // Ball: the unreachable part of d (along b⊥) is 0.5; a ball of 0.4 misses it.
        let perp = Vector2::new(-0.8, 0.6);
        let d = 2.0 * b + 0.5 * perp;
        assert!(min_energy(&w, &d, Terminal::Ball { tol: 0.4 }).is_none());
        let m = min_energy(&w, &d, Terminal::Ball { tol: 0.6 }).unwrap();
        // Move along b until the miss has norm 0.6: |2 - s|^2 + 0.25 = 0.36.
        let s = 2.0 - (0.36_f64 - 0.25).sqrt();
        assert!((m.cost - 0.5 * s * s).abs() < 1e-9, "{}", m.cost);
    }

    #[test]
    fn inside_the_ball_costs_nothing() {
        let w = Matrix2::identity();
        let m = min_energy(&w, &Vector2::new(0.05, 0.0), Terminal::Ball { tol: 0.1 }).unwrap();
        assert_eq!(m.cost, 0.0);
        assert_eq!(m.lambda, Vector2::zeros());
    }
}
