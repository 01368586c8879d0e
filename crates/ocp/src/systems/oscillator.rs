//! The harmonic oscillator x'' + w^2 x = u of the paper (w = 0: the double integrator).

use nalgebra::{SMatrix, SVector, Vector1, Vector2};

use crate::system::{LinearForm, System};

/// x1' = x2, x2' = -w^2 x1 + u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// Angular frequency w >= 0.
    pub omega: f64,
}

impl System<2, 1> for Oscillator {
    fn name(&self) -> &'static str {
        "oscillator"
    }

    #[inline]
    fn dynamics(&self, x: &Vector2<f64>, u: &Vector1<f64>) -> Vector2<f64> {
        Vector2::new(x[1], -self.omega * self.omega * x[0] + u[0])
    }

    fn linear_form(&self) -> Option<LinearForm<2, 1>> {
        Some(LinearForm {
            a: SMatrix::<f64, 2, 2>::new(0.0, 1.0, -self.omega * self.omega, 0.0),
            b: SVector::<f64, 2>::new(0.0, 1.0),
        })
    }

    fn state_names(&self) -> [&'static str; 2] {
        ["x1", "x2"]
    }
}
