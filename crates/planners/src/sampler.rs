//! Control sampling: the paper's mixed continuous/integer distribution and the schedule of
//! its mixing probability p.

use nalgebra::SVector;
use ocp::BoxBounds;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// Whether a mixed draw was continuous or integer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawKind {
    /// Uniform on [u_min, u_max].
    Continuous,
    /// Uniform on the integers in [u_min, u_max].
    Integer,
}

/// The paper's mixed control distribution (`random_control` in Algorithm 1).
///
/// With probability `p` the control is continuous, uniform on [u_min, u_max]; otherwise it is
/// a uniform random integer in {ceil(u_min), ..., floor(u_max)}, independently per control
/// dimension. One coin decides "continuous or integer" for the whole control vector, as the
/// pseudocode draws one `u_rand` per call.
///
/// This follows the pseudocode (`if u_rand < prob_contr: continuous`) and the text ("the larger
/// p is, the more continuous samples there are"). The paper's formula (3) states the opposite
/// assignment (integer with probability p); we do not follow formula (3).
///
/// Each draw takes the coin first, then one number per dimension (an integer draw may take a
/// few more: `random_range` rejects to stay exactly uniform).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixedControlSampler<const NU: usize> {
    bounds: BoxBounds<NU>,
    int_lo: [i64; NU],
    int_hi: [i64; NU],
    has_integers: bool,
}

impl<const NU: usize> MixedControlSampler<NU> {
    /// A sampler on `bounds`. Fails if some dimension contains no integer (then only p = 1
    /// would be usable; use [`MixedControlSampler::continuous_only`]).
    pub fn new(bounds: BoxBounds<NU>) -> Result<Self, PlanError> {
        let mut int_lo = [0; NU];
        let mut int_hi = [0; NU];
        for i in 0..NU {
            let (lo, hi) = (bounds.min[i].ceil(), bounds.max[i].floor());
            // NaN bounds, an empty range or one beyond i64 give no usable integer.
            let usable = lo <= hi && lo >= i64::MIN as f64 && hi <= i64::MAX as f64;
            if !usable {
                return Err(PlanError::NoIntegerControl {
                    dim: i,
                    u_min: bounds.min[i],
                    u_max: bounds.max[i],
                });
            }
            int_lo[i] = lo as i64;
            int_hi[i] = hi as i64;
        }
        Ok(Self {
            bounds,
            int_lo,
            int_hi,
            has_integers: true,
        })
    }

    /// A sampler for p = 1 only (no integer in some dimension); integer draws fall back to
    /// continuous ones.
    pub fn continuous_only(bounds: BoxBounds<NU>) -> Self {
        Self {
            bounds,
            int_lo: [1; NU],
            int_hi: [0; NU],
            has_integers: false,
        }
    }

    /// The control bounds.
    pub fn bounds(&self) -> &BoxBounds<NU> {
        &self.bounds
    }

    /// The integer range {lo..=hi} of dimension `i`, if it is not empty.
    pub fn integer_range(&self, i: usize) -> Option<(i64, i64)> {
        (self.int_lo[i] <= self.int_hi[i]).then_some((self.int_lo[i], self.int_hi[i]))
    }

    /// One control: continuous with probability `p`, else integer.
    #[inline]
    pub fn sample<R: Rng + ?Sized>(&self, p: f64, rng: &mut R) -> (SVector<f64, NU>, DrawKind) {
        // The coin is drawn first, always, so the stream does not depend on p.
        let continuous = rng.random::<f64>() < p || !self.has_integers;
        if continuous {
            (self.continuous(rng), DrawKind::Continuous)
        } else {
            (self.integer(rng), DrawKind::Integer)
        }
    }

    /// A control uniform on the box (clamped so rounding never leaves it).
    #[inline]
    pub fn continuous<R: Rng + ?Sized>(&self, rng: &mut R) -> SVector<f64, NU> {
        SVector::from_fn(|i, _| {
            let (lo, hi) = (self.bounds.min[i], self.bounds.max[i]);
            (lo + (hi - lo) * rng.random::<f64>()).clamp(lo, hi)
        })
    }

    /// A control with each component a uniform integer in its range.
    ///
    /// # Panics
    /// If the sampler was built with [`MixedControlSampler::continuous_only`].
    #[inline]
    pub fn integer<R: Rng + ?Sized>(&self, rng: &mut R) -> SVector<f64, NU> {
        SVector::from_fn(|i, _| rng.random_range(self.int_lo[i]..=self.int_hi[i]) as f64)
    }
}

/// How the probability p of a continuous control evolves with the tree size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ProbSchedule {
    /// p fixed (the paper's `prob_contr`).
    Constant(f64),
    /// The paper's proposed coarse-to-fine scheme: p ramps linearly from `p_start` (one-node
    /// tree) to `p_end` (`ramp_nodes` nodes), then stays at `p_end`.
    Linear {
        /// p with a one-node tree.
        p_start: f64,
        /// p from `ramp_nodes` nodes on.
        p_end: f64,
        /// Tree size at which p reaches `p_end` (>= 1).
        ramp_nodes: usize,
    },
}

impl ProbSchedule {
    /// p for a tree of `nodes` nodes.
    #[inline]
    pub fn p(&self, nodes: usize) -> f64 {
        match *self {
            Self::Constant(p) => p,
            Self::Linear {
                p_start,
                p_end,
                ramp_nodes,
            } => {
                if nodes >= ramp_nodes || ramp_nodes <= 1 {
                    p_end
                } else {
                    let t = nodes.saturating_sub(1) as f64 / (ramp_nodes - 1) as f64;
                    p_start + (p_end - p_start) * t
                }
            }
        }
    }

    /// The smallest p the schedule takes.
    pub fn min_p(&self) -> f64 {
        match *self {
            Self::Constant(p) => p,
            Self::Linear { p_start, p_end, .. } => p_start.min(p_end),
        }
    }

    /// Check that every p is a probability and the ramp is at least one node long.
    pub fn validate(&self) -> Result<(), PlanError> {
        let ps: &[(&'static str, f64)] = match self {
            Self::Constant(p) => &[("prob_contr", *p)],
            Self::Linear {
                p_start,
                p_end,
                ramp_nodes,
            } => {
                if *ramp_nodes == 0 {
                    return Err(PlanError::InvalidConfig {
                        field: "schedule.ramp_nodes",
                        reason: "must be at least 1".into(),
                    });
                }
                &[("schedule.p_start", *p_start), ("schedule.p_end", *p_end)]
            }
        };
        for &(field, p) in ps {
            if !(0.0..=1.0).contains(&p) {
                return Err(PlanError::InvalidConfig {
                    field,
                    reason: format!("must be a probability in [0, 1] (got {p})"),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_start_middle_end() {
        let s = ProbSchedule::Linear {
            p_start: 0.1,
            p_end: 0.9,
            ramp_nodes: 301,
        };
        assert_eq!(s.p(1), 0.1);
        assert!((s.p(151) - 0.5).abs() < 1e-15, "{}", s.p(151));
        assert_eq!(s.p(301), 0.9);
        assert_eq!(s.p(10_000), 0.9);
        assert!(s.p(100) > s.p(99));
        assert_eq!(ProbSchedule::Constant(0.3).p(12345), 0.3);
        let one = ProbSchedule::Linear {
            p_start: 0.1,
            p_end: 0.7,
            ramp_nodes: 1,
        };
        assert_eq!(one.p(1), 0.7);
    }

    #[test]
    fn schedule_validation() {
        assert!(ProbSchedule::Constant(1.5).validate().is_err());
        assert!(ProbSchedule::Constant(f64::NAN).validate().is_err());
        assert!(
            ProbSchedule::Linear {
                p_start: 0.1,
                p_end: 0.9,
                ramp_nodes: 0
            }
            .validate()
            .is_err()
        );
        assert!(ProbSchedule::Constant(0.5).validate().is_ok());
    }

    #[test]
    fn no_integer_in_bounds_is_an_error() {
        use nalgebra::Vector1;
        let b = BoxBounds::new(Vector1::new(0.2), Vector1::new(0.8));
        assert!(matches!(
            MixedControlSampler::new(b),
            Err(PlanError::NoIntegerControl { dim: 0, .. })
        ));
        let s = MixedControlSampler::continuous_only(b);
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
        for _ in 0..100 {
            let (u, kind) = s.sample(0.0, &mut rng);
            assert_eq!(kind, DrawKind::Continuous);
            assert!((0.2..=0.8).contains(&u[0]));
        }
    }
}
