//! Axis-aligned boxes for states and controls.

use nalgebra::SVector;
use rand::Rng;

/// An axis-aligned box [min, max] in R^N (closed on both sides).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxBounds<const N: usize> {
    /// Lower corner.
    pub min: SVector<f64, N>,
    /// Upper corner.
    pub max: SVector<f64, N>,
}

impl<const N: usize> BoxBounds<N> {
    /// A box from its corners (validated by the spec loader: min < max componentwise).
    pub fn new(min: SVector<f64, N>, max: SVector<f64, N>) -> Self {
        Self { min, max }
    }

    /// Whether `x` lies inside the closed box.
    #[inline]
    pub fn contains(&self, x: &SVector<f64, N>) -> bool {
        (0..N).all(|i| x[i] >= self.min[i] && x[i] <= self.max[i])
    }

    /// A point drawn uniformly from the box.
    #[inline]
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.min[i] + (self.max[i] - self.min[i]) * rng.random::<f64>())
    }

    /// Edge lengths.
    pub fn extent(&self) -> SVector<f64, N> {
        self.max - self.min
    }
}
