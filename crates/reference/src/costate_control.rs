//! The costate-driven control of the oscillator family and its exact integrals.
//!
//! Pontryagin's principle for min ∫ r/2 u^2 dt, x' = A x + B u, u in [u_min, u_max], gives
//! u(t) = sat(g(T - t)^T λ / r) with g(s) = e^{A s} B and λ the terminal costate (sign
//! convention: λ = -p(T)). For the oscillator g(s) = (sin(ws)/w, cos(ws)), so the unsaturated
//! control is a sinusoid in t (a straight line for w = 0). [`CostateControl`] splits [0, T] into
//! pieces where the control is free or saturated (switch times found to machine precision by
//! bisection between the extrema of the sinusoid) and integrates every piece in closed form
//! with [`crate::oscillator_closed_form`]: the reached state, the cost, and the Hessian of the
//! dual function that shooting minimises.

use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use crate::oscillator_closed_form::{gramian, input_response, input_response_integral, transition};

/// Whether the control is free or at a bound on a piece.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Saturation {
    /// u = g^T λ / r, strictly inside the bounds.
    Free,
    /// u = u_max.
    Upper,
    /// u = u_min.
    Lower,
}

/// A piece of the horizon, in time to go s = T - t: s in [s_start, s_end].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Piece {
    /// Start (time to go).
    pub s_start: f64,
    /// End (time to go).
    pub s_end: f64,
    /// The control's regime on the piece.
    pub saturation: Saturation,
}

/// u(t) = sat(g(T - t)^T λ / r) on [0, T] for an oscillator of frequency w.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostateControl {
    /// Angular frequency w.
    pub omega: f64,
    /// Cost weight r in r/2 u^2.
    pub weight: f64,
    /// Lower control bound.
    pub u_min: f64,
    /// Upper control bound.
    pub u_max: f64,
    /// Horizon T.
    pub horizon: f64,
    /// Terminal costate λ.
    pub lambda: Vector2<f64>,
    /// The pieces, ordered by time to go (so the last piece starts at t = 0).
    pub pieces: Vec<Piece>,
}

impl CostateControl {
    /// The control law for costate `lambda` (bounds may be infinite).
    pub fn new(
        omega: f64,
        weight: f64,
        (u_min, u_max): (f64, f64),
        horizon: f64,
        lambda: Vector2<f64>,
    ) -> Self {
        let raw = |s: f64| input_response(omega, s).dot(&lambda) / weight;
        let cuts = crossings(omega, horizon, &lambda, raw, &[u_min, u_max]);
        let mut pieces: Vec<Piece> = Vec::with_capacity(cuts.len());
        for win in cuts.windows(2) {
            let v = raw(0.5 * (win[0] + win[1]));
            let saturation = if v > u_max {
                Saturation::Upper
            } else if v < u_min {
                Saturation::Lower
            } else {
                Saturation::Free
            };
            match pieces.last_mut() {
                Some(last) if last.saturation == saturation => last.s_end = win[1],
                _ => pieces.push(Piece {
                    s_start: win[0],
                    s_end: win[1],
                    saturation,
                }),
            }
        }
        Self {
            omega,
            weight,
            u_min,
            u_max,
            horizon,
            lambda,
            pieces,
        }
    }

    /// The unsaturated control g(s)^T λ / r at time to go s.
    pub fn unsaturated_at_time_to_go(&self, s: f64) -> f64 {
        input_response(self.omega, s).dot(&self.lambda) / self.weight
    }

    /// u(t).
    pub fn control(&self, t: f64) -> f64 {
        self.unsaturated_at_time_to_go(self.horizon - t)
            .clamp(self.u_min, self.u_max)
    }

    /// Whether the control reaches a bound anywhere.
    pub fn saturates(&self) -> bool {
        self.pieces.iter().any(|p| p.saturation != Saturation::Free)
    }

    /// The times t where the control enters or leaves a bound, ascending.
    pub fn switch_times(&self) -> Vec<f64> {
        let mut t: Vec<f64> = self
            .pieces
            .iter()
            .skip(1)
            .map(|p| self.horizon - p.s_start)
            .collect();
        t.reverse();
        t
    }

    fn level(&self, p: &Piece) -> f64 {
        match p.saturation {
            Saturation::Upper => self.u_max,
            Saturation::Lower => self.u_min,
            Saturation::Free => f64::NAN,
        }
    }

    /// ∫ g(s) u(s) ds over time to go s in [a, b] (0 <= a <= b <= T).
    pub fn response_between(&self, a: f64, b: f64) -> Vector2<f64> {
        let mut acc = Vector2::zeros();
        for p in &self.pieces {
            let (lo, hi) = (p.s_start.max(a), p.s_end.min(b));
            if lo >= hi {
                continue;
            }
            acc += match p.saturation {
                Saturation::Free => {
                    (gramian(self.omega, hi) - gramian(self.omega, lo)) * self.lambda / self.weight
                }
                _ => {
                    (input_response_integral(self.omega, hi)
                        - input_response_integral(self.omega, lo))
                        * self.level(p)
                }
            };
        }
        acc
    }

    /// ∫_0^T e^{A(T-t)} B u(t) dt: x(T) = e^{AT} x0 + this.
    pub fn response(&self) -> Vector2<f64> {
        self.response_between(0.0, self.horizon)
    }

    /// x(t) from x(0) = x0: e^{At} x0 + e^{-A(T-t)} ∫_{T-t}^{T} g(s) u(s) ds.
    pub fn state(&self, x0: &Vector2<f64>, t: f64) -> Vector2<f64> {
        let to_go = self.horizon - t;
        transition(self.omega, t) * x0
            + transition(self.omega, -to_go) * self.response_between(to_go, self.horizon)
    }

    /// J = ∫_0^T r/2 u^2 dt, in closed form.
    pub fn cost(&self) -> f64 {
        self.pieces
            .iter()
            .map(|p| match p.saturation {
                Saturation::Free => {
                    let dw = gramian(self.omega, p.s_end) - gramian(self.omega, p.s_start);
                    0.5 * self.lambda.dot(&(dw * self.lambda)) / self.weight
                }
                _ => 0.5 * self.weight * self.level(p).powi(2) * (p.s_end - p.s_start),
            })
            .sum()
    }

    /// Φ(λ) = ∫ max_{u in [u_min, u_max]} (u g^T λ - r/2 u^2) ds, the conjugate of the cost
    /// (its gradient is [`Self::response`], its Hessian [`Self::free_gramian`]).
    pub fn conjugate(&self) -> f64 {
        self.pieces
            .iter()
            .map(|p| match p.saturation {
                Saturation::Free => {
                    let dw = gramian(self.omega, p.s_end) - gramian(self.omega, p.s_start);
                    0.5 * self.lambda.dot(&(dw * self.lambda)) / self.weight
                }
                _ => {
                    let c = self.level(p);
                    let dg = input_response_integral(self.omega, p.s_end)
                        - input_response_integral(self.omega, p.s_start);
                    c * self.lambda.dot(&dg) - 0.5 * self.weight * c * c * (p.s_end - p.s_start)
                }
            })
            .sum()
    }

    /// ∫ over the free pieces of g g^T / r: the Jacobian of [`Self::response`] in λ.
    pub fn free_gramian(&self) -> Matrix2<f64> {
        self.pieces
            .iter()
            .filter(|p| p.saturation == Saturation::Free)
            .map(|p| (gramian(self.omega, p.s_end) - gramian(self.omega, p.s_start)) / self.weight)
            .sum()
    }

    /// max |u(t)| over [0, T] (the extrema of the sinusoid, clamped, and the end points).
    pub fn max_abs_control(&self) -> f64 {
        let mut m = self
            .control(0.0)
            .abs()
            .max(self.control(self.horizon).abs());
        for s in extrema(self.omega, self.horizon, &self.lambda) {
            m = m.max(self.control(self.horizon - s).abs());
        }
        m
    }
}

/// The support function σ(dir) = max over admissible u of dir^T ∫_0^T g(s) u(s) ds: the
/// reachable set's extent in direction `dir` (bang-bang on the sign of g^T dir).
pub fn support(omega: f64, horizon: f64, (u_min, u_max): (f64, f64), dir: &Vector2<f64>) -> f64 {
    let q = |s: f64| input_response(omega, s).dot(dir);
    let cuts = crossings(omega, horizon, dir, q, &[0.0]);
    cuts.windows(2)
        .map(|w| {
            let c = if q(0.5 * (w[0] + w[1])) > 0.0 {
                u_max
            } else {
                u_min
            };
            c * dir
                .dot(&(input_response_integral(omega, w[1]) - input_response_integral(omega, w[0])))
        })
        .sum()
}

/// Interior extrema of s -> g(s)^T λ on (0, T): where λ1 cos(ws) = λ2 w sin(ws).
fn extrema(omega: f64, horizon: f64, lambda: &Vector2<f64>) -> Vec<f64> {
    if omega == 0.0 || (lambda[0] == 0.0 && lambda[1] == 0.0) {
        return Vec::new();
    }
    let theta0 = lambda[0].atan2(lambda[1] * omega);
    let pi = std::f64::consts::PI;
    let k_lo = (-theta0 / pi).floor() as i64;
    let k_hi = ((omega * horizon - theta0) / pi).ceil() as i64;
    (k_lo..=k_hi)
        .map(|k| (theta0 + k as f64 * pi) / omega)
        .filter(|&s| s > 0.0 && s < horizon)
        .collect()
}

/// 0, the times to go in (0, T) where `f` crosses one of `levels`, and T, ascending.
/// `f` is s -> g(s)^T λ (scaled): monotone between consecutive extrema, so each level
/// crosses at most once per monotone segment and bisection finds it to machine precision.
fn crossings(
    omega: f64,
    horizon: f64,
    lambda: &Vector2<f64>,
    f: impl Fn(f64) -> f64,
    levels: &[f64],
) -> Vec<f64> {
    let mut knots = vec![0.0];
    knots.extend(extrema(omega, horizon, lambda));
    knots.push(horizon);
    let mut cuts = vec![0.0];
    for seg in knots.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let (fa, fb) = (f(a), f(b));
        let mut roots: Vec<f64> = levels
            .iter()
            .filter(|c| c.is_finite() && (fa - **c) * (fb - **c) < 0.0)
            .map(|&c| bisect(|s| f(s) - c, a, b, fa - c))
            .collect();
        roots.sort_by(f64::total_cmp);
        cuts.extend(roots);
    }
    cuts.push(horizon);
    cuts.dedup_by(|x, y| *x <= *y);
    cuts
}

/// A root of `f` in [a, b], given f(a) = fa with f(a) f(b) < 0.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, fa: f64) -> f64 {
    let positive_at_a = fa > 0.0;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if !(m > a && m < b) {
            break;
        }
        if (f(m) > 0.0) == positive_at_a {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(omega: f64, lambda: Vector2<f64>) -> CostateControl {
        CostateControl::new(omega, 1.0, (-1.0, 1.5), 7.0, lambda)
    }

    /// Trapezoid quadrature of ∫_0^T g(s) u(s) ds and ∫ u^2/2, for checking the closed forms.
    fn quadrature(c: &CostateControl) -> (Vector2<f64>, f64) {
        let n = 400_000;
        let h = c.horizon / n as f64;
        let mut resp = Vector2::zeros();
        let mut cost = 0.0;
        for i in 0..=n {
            let s = i as f64 * h;
            let wgt = if i == 0 || i == n { 0.5 * h } else { h };
            let u = c.unsaturated_at_time_to_go(s).clamp(c.u_min, c.u_max);
            resp += input_response(c.omega, s) * u * wgt;
            cost += 0.5 * u * u * wgt;
        }
        (resp, cost)
    }

    #[test]
    fn pieces_integrate_like_quadrature() {
        for omega in [0.0, 0.8, 2.0] {
            for lambda in [
                Vector2::new(0.4, 2.0),
                Vector2::new(-1.3, 0.2),
                Vector2::new(0.1, 0.1),
            ] {
                let c = law(omega, lambda);
                let (r, j) = quadrature(&c);
                assert!((c.response() - r).norm() < 1e-8, "{omega} {lambda}");
                assert!((c.cost() - j).abs() < 1e-8, "{omega} {lambda}");
                // Switch points: the unsaturated control equals a bound there.
                for t in c.switch_times() {
                    let v = c.unsaturated_at_time_to_go(c.horizon - t);
                    assert!((v - 1.5).abs() < 1e-12 || (v + 1.0).abs() < 1e-12, "{v}");
                }
            }
        }
    }

    #[test]
    fn response_jacobian_is_the_free_gramian() {
        let c = law(1.0, Vector2::new(0.7, 1.9));
        assert!(c.saturates());
        let h = 1e-6;
        for j in 0..2 {
            let mut dl = Vector2::zeros();
            dl[j] = h;
            let fd = (law(1.0, c.lambda + dl).response() - law(1.0, c.lambda - dl).response())
                / (2.0 * h);
            let col = c.free_gramian().column(j).into_owned();
            assert!((fd - col).norm() < 1e-7, "{fd} vs {col}");
            // and the conjugate's gradient is the response
            let dphi = (law(1.0, c.lambda + dl).conjugate() - law(1.0, c.lambda - dl).conjugate())
                / (2.0 * h);
            assert!((dphi - c.response()[j]).abs() < 1e-7);
        }
    }

    #[test]
    fn support_is_the_bang_bang_response() {
        let dir = Vector2::new(0.6, -0.8);
        let s = support(1.0, 7.0, (-1.0, 1.5), &dir);
        // A huge costate saturates everywhere: its response is the bang-bang one.
        let c = law(1.0, dir * 1e9);
        assert!((s - dir.dot(&c.response())).abs() < 1e-6, "{s}");
    }
}
