//! [`ExpressionSystem`]: an [`ExpressionModel`] with its dimensions fixed, as a [`System`].

use std::sync::Arc;

use nalgebra::{SMatrix, SVector};

use super::compiled::MAX_SLOTS;
use super::model::ExpressionModel;
use crate::system::{LinearForm, System};

/// An expression system with `NX` states and `NU` controls. Cloning shares the model.
///
/// When every Jacobian entry is a constant (and f(0, 0) = 0) the system is linear: it has
/// a [`LinearForm`] and evaluates x' = A x + B u, exactly as a built-in linear system does.
/// Otherwise each dynamics row is evaluated by exmex, the Jacobians by exmex's symbolic
/// partial derivatives.
#[derive(Debug, Clone)]
pub struct ExpressionSystem<const NX: usize, const NU: usize> {
    model: Arc<ExpressionModel>,
    linear: Option<LinearForm<NX, NU>>,
}

impl<const NX: usize, const NU: usize> ExpressionSystem<NX, NU> {
    /// The typed system of `model`, None unless it has `NX` states and `NU` controls.
    pub fn new(model: Arc<ExpressionModel>) -> Option<Self> {
        if model.nx() != NX || model.nu() != NU {
            return None;
        }
        let linear = model.linear().map(|(a, b)| LinearForm {
            a: SMatrix::from_row_slice(a),
            b: SMatrix::from_row_slice(b),
        });
        Some(Self { model, linear })
    }

    /// The model.
    pub fn model(&self) -> &ExpressionModel {
        &self.model
    }

    #[inline]
    fn slots(x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> [f64; MAX_SLOTS] {
        let mut all = [0.0; MAX_SLOTS];
        all[..NX].copy_from_slice(x.as_slice());
        all[NX..NX + NU].copy_from_slice(u.as_slice());
        all
    }
}

impl<const NX: usize, const NU: usize> System<NX, NU> for ExpressionSystem<NX, NU> {
    fn name(&self) -> &'static str {
        "expression"
    }

    #[inline]
    fn dynamics(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX> {
        if let Some(l) = &self.linear {
            return l.a * x + l.b * u;
        }
        let all = Self::slots(x, u);
        let rows = self.model.rows();
        SVector::from_fn(|i, _| rows[i].eval(&all))
    }

    fn linear_form(&self) -> Option<LinearForm<NX, NU>> {
        self.linear
    }

    fn jacobians(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> Option<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>)> {
        if let Some(l) = &self.linear {
            return Some((l.a, l.b));
        }
        let all = Self::slots(x, u);
        let mut a = SMatrix::<f64, NX, NX>::zeros();
        let mut b = SMatrix::<f64, NX, NU>::zeros();
        let mut row = [0.0; MAX_SLOTS];
        for (i, r) in self.model.rows().iter().enumerate() {
            r.eval_partials(&all, &mut row[..NX + NU]);
            for j in 0..NX {
                a[(i, j)] = row[j];
            }
            for j in 0..NU {
                b[(i, j)] = row[NX + j];
            }
        }
        Some((a, b))
    }

    fn state_names(&self) -> [&str; NX] {
        std::array::from_fn(|i| self.model.states()[i].as_str())
    }

    fn angle_coordinates(&self) -> [bool; NX] {
        std::array::from_fn(|i| self.model.angles()[i])
    }
}
