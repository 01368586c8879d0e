//! The dynamical-system interface.

use nalgebra::{SMatrix, SVector};

/// The linear form x' = A x + B u of a linear time-invariant system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearForm<const NX: usize, const NU: usize> {
    /// State matrix A.
    pub a: SMatrix<f64, NX, NX>,
    /// Input matrix B.
    pub b: SMatrix<f64, NX, NU>,
}

/// A continuous-time system x' = f(x, u) with `NX` states and `NU` controls.
pub trait System<const NX: usize, const NU: usize>: Clone + Send + Sync + std::fmt::Debug {
    /// The system's name as written in problem files.
    fn name(&self) -> &'static str;

    /// The vector field f(x, u). Called several times per planner iteration: it must not
    /// allocate.
    fn dynamics(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX>;

    /// The linear form, when the system is linear time-invariant.
    fn linear_form(&self) -> Option<LinearForm<NX, NU>> {
        None
    }

    /// Analytic Jacobians (df/dx, df/du) at (x, u), when the system provides them.
    fn jacobians(
        &self,
        _x: &SVector<f64, NX>,
        _u: &SVector<f64, NU>,
    ) -> Option<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>)> {
        self.linear_form().map(|l| (l.a, l.b))
    }

    /// Names of the state coordinates, for tables and plots (borrowed from the system: an
    /// expression system's names come from its problem file).
    fn state_names(&self) -> [&str; NX];

    /// Which state coordinates are angles (radians), which plots wrap to (-pi, pi] with
    /// [`wrap_angle`]. Default: none. The planner itself never wraps: its goal ball and
    /// nearest-neighbour search are Euclidean on the raw coordinates.
    fn angle_coordinates(&self) -> [bool; NX] {
        [false; NX]
    }
}

/// `a` wrapped to (-pi, pi] (pi stays pi, -pi becomes pi); non-finite values pass through.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if !a.is_finite() {
        return a;
    }
    let r = a.rem_euclid(TAU); // in [0, 2 pi)
    if r > PI { r - TAU } else { r }
}
