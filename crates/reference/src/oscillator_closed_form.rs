//! Closed forms for the oscillator family x'' + w^2 x = u (w >= 0; w = 0 the double
//! integrator), A = [[0, 1], [-w^2, 0]], B = (0, 1)^T.
//!
//! With s the time to go, g(s) = e^{A s} B = (sin(ws)/w, cos(ws)). Everything the
//! Pontryagin references need is an integral of g or of g g^T, in closed form (no
//! quadrature), written with sinc-type functions so that w -> 0 is exact and smooth:
//!
//! - e^{A t} = [[cos wt, t sinc(wt)], [-w sin wt, cos wt]];
//! - ∫_0^s g = (s^2/2 sinc^2(ws/2), s sinc(ws));
//! - the controllability Gramian W(s) = ∫_0^s g g^T with
//!   W11 = 2 s^3 f(2ws), f(θ) = (θ - sin θ)/θ^3, W12 = s^2/2 sinc^2(ws), W22 = s/2 (1 + sinc(2ws)).

use nalgebra::{Matrix2, Vector2};

/// sin(x)/x, 1 at 0.
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        // 1 - x^2/6 + x^4/120: the next term is below 1e-18.
        let x2 = x * x;
        1.0 - x2 / 6.0 * (1.0 - x2 / 20.0)
    } else {
        x.sin() / x
    }
}

/// (θ - sin θ)/θ^3, 1/6 at 0 (series below |θ| = 1, where the subtraction would cancel).
fn theta_minus_sin_over_cube(theta: f64) -> f64 {
    if theta.abs() < 1.0 {
        // Σ_k (-1)^k θ^{2k} / (2k+3)!
        let t2 = theta * theta;
        let mut term: f64 = 1.0 / 6.0;
        let mut sum = term;
        let mut k = 0.0;
        while term.abs() > 1e-18 * sum.abs() {
            k += 1.0;
            term *= -t2 / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
            sum += term;
        }
        sum
    } else {
        (theta - theta.sin()) / (theta * theta * theta)
    }
}

/// The state-transition matrix e^{A t}.
pub fn transition(omega: f64, t: f64) -> Matrix2<f64> {
    let (s, c) = (omega * t).sin_cos();
    Matrix2::new(c, t * sinc(omega * t), -omega * s, c)
}

/// g(s) = e^{A s} B.
pub fn input_response(omega: f64, s: f64) -> Vector2<f64> {
    Vector2::new(s * sinc(omega * s), (omega * s).cos())
}

/// ∫_0^s g(σ) dσ: the state reached from rest by a unit constant control held for s.
pub fn input_response_integral(omega: f64, s: f64) -> Vector2<f64> {
    let h = sinc(0.5 * omega * s);
    Vector2::new(0.5 * s * s * h * h, s * sinc(omega * s))
}

/// The controllability Gramian W(s) = ∫_0^s e^{Aσ} B B^T e^{A^T σ} dσ.
pub fn gramian(omega: f64, s: f64) -> Matrix2<f64> {
    let h = sinc(omega * s);
    let w11 = 2.0 * s * s * s * theta_minus_sin_over_cube(2.0 * omega * s);
    let w12 = 0.5 * s * s * h * h;
    let w22 = 0.5 * s * (1.0 + sinc(2.0 * omega * s));
    Matrix2::new(w11, w12, w12, w22)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Composite Simpson on [0, s] with n (even) panels, for checking the closed forms.
    fn simpson<F: Fn(f64) -> Matrix2<f64>>(f: F, s: f64, n: usize) -> Matrix2<f64> {
        let h = s / n as f64;
        let mut acc = f(0.0) + f(s);
        for i in 1..n {
            acc += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        acc * (h / 3.0)
    }

    #[test]
    fn gramian_matches_quadrature() {
        for omega in [0.0, 1e-7, 1e-3, 0.3, 1.0, 2.7] {
            for s in [1e-3, 0.1, 1.8, 7.0] {
                let g = |t: f64| {
                    let v = input_response(omega, t);
                    v * v.transpose()
                };
                let q = simpson(g, s, 2000);
                let w = gramian(omega, s);
                assert!(
                    (w - q).norm() <= 1e-11 * q.norm(),
                    "w {omega} s {s}: {w} vs {q}"
                );
                let gi = simpson(
                    |t| {
                        let v = input_response(omega, t);
                        Matrix2::new(v[0], 0.0, v[1], 0.0)
                    },
                    s,
                    2000,
                );
                let i = input_response_integral(omega, s);
                let err = (i[0] - gi[(0, 0)]).abs() + (i[1] - gi[(1, 0)]).abs();
                assert!(
                    err <= 1e-11 * (1.0 + s * s),
                    "w {omega} s {s}: {i} vs {gi} err {err}"
                );
            }
        }
    }

    #[test]
    fn double_integrator_limits() {
        let w = gramian(0.0, 2.0);
        assert!((w - Matrix2::new(8.0 / 3.0, 2.0, 2.0, 2.0)).norm() < 1e-15);
        assert_eq!(transition(0.0, 2.0), Matrix2::new(1.0, 2.0, 0.0, 1.0));
    }

    #[test]
    fn transition_is_the_matrix_exponential() {
        for omega in [0.0, 0.5, 1.0, 3.0] {
            let a = Matrix2::new(0.0, 1.0, -omega * omega, 0.0);
            for t in [0.1, 1.0, 4.0] {
                assert!(((a * t).exp() - transition(omega, t)).norm() < 1e-12);
            }
        }
    }
}
