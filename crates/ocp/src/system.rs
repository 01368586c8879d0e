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

    /// The vector field f(x, u).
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

    /// Names of the state coordinates, for tables and plots.
    fn state_names(&self) -> [&'static str; NX];
}
