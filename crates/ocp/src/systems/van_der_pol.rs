//! The forced Van der Pol oscillator x'' - mu (1 - x^2) x' + x = u.
//!
//! State (x, v) with v = x':
//!
//! ```text
//! x' = v
//! v' = mu (1 - x^2) v - x + u
//! ```
//!
//! Van der Pol, "On relaxation-oscillations", *Phil. Mag.* 2 (1926) 978–992; see Strogatz,
//! *Nonlinear Dynamics and Chaos*, §7.5. For mu > 0 the origin is unstable and every other
//! uncontrolled trajectory tends to a stable limit cycle of amplitude about 2; mu = 0 is the
//! undamped unit oscillator.

use nalgebra::{Matrix2, Vector1, Vector2};

use crate::system::System;

/// x' = v, v' = mu (1 - x^2) v - x + u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VanDerPol {
    /// Nonlinear damping mu >= 0.
    pub mu: f64,
}

impl System<2, 1> for VanDerPol {
    fn name(&self) -> &'static str {
        "van-der-pol"
    }

    #[inline]
    fn dynamics(&self, x: &Vector2<f64>, u: &Vector1<f64>) -> Vector2<f64> {
        Vector2::new(x[1], self.mu * (1.0 - x[0] * x[0]) * x[1] - x[0] + u[0])
    }

    fn jacobians(
        &self,
        x: &Vector2<f64>,
        _u: &Vector1<f64>,
    ) -> Option<(Matrix2<f64>, Vector2<f64>)> {
        let a = Matrix2::new(
            0.0,
            1.0,
            -2.0 * self.mu * x[0] * x[1] - 1.0,
            self.mu * (1.0 - x[0] * x[0]),
        );
        Some((a, Vector2::new(0.0, 1.0)))
    }

    fn state_names(&self) -> [&'static str; 2] {
        ["x", "v"]
    }
}
