//! Summary statistics used by the experiment tables and reports.

use serde::Serialize;

/// A proportion with its 95% Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Proportion {
    /// Successes.
    pub successes: usize,
    /// Trials.
    pub trials: usize,
    /// successes / trials.
    pub rate: f64,
    /// Lower end of the 95% Wilson interval.
    pub lower: f64,
    /// Upper end of the 95% Wilson interval.
    pub upper: f64,
}

/// z for a two-sided 95% interval.
const Z95: f64 = 1.959_963_984_540_054;

impl Proportion {
    /// The rate and its 95% Wilson score interval.
    pub fn wilson(successes: usize, trials: usize) -> Self {
        if trials == 0 {
            return Self {
                successes,
                trials,
                rate: f64::NAN,
                lower: 0.0,
                upper: 1.0,
            };
        }
        let n = trials as f64;
        let p = successes as f64 / n;
        let z2 = Z95 * Z95;
        let denom = 1.0 + z2 / n;
        let centre = (p + z2 / (2.0 * n)) / denom;
        let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
        Self {
            successes,
            trials,
            rate: p,
            lower: (centre - half).max(0.0),
            upper: (centre + half).min(1.0),
        }
    }
}

/// Mean, median, quartiles and extremes of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Smallest value.
    pub min: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Largest value.
    pub max: f64,
}

impl Summary {
    /// Summarise `values` (None when empty). Quantiles interpolate linearly (type 7).
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Some(Self {
            n: v.len(),
            mean: v.iter().sum::<f64>() / v.len() as f64,
            min: v[0],
            q1: quantile_sorted(&v, 0.25),
            median: quantile_sorted(&v, 0.5),
            q3: quantile_sorted(&v, 0.75),
            max: v[v.len() - 1],
        })
    }
}

/// The q-quantile of sorted, non-empty `v` by linear interpolation.
pub fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    let h = (v.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_reference_values() {
        // 24 of 30: 80%, Wilson 95% interval (0.627, 0.905) to 3 decimals.
        let p = Proportion::wilson(24, 30);
        assert!((p.lower - 0.6270).abs() < 5e-4, "{}", p.lower);
        assert!((p.upper - 0.9049).abs() < 5e-4, "{}", p.upper);
        let all = Proportion::wilson(10, 10);
        assert!((all.upper - 1.0).abs() < 1e-12, "{}", all.upper);
        // 10 of 10: lower end (n / (n + z^2)) = 0.7225.
        assert!((all.lower - 0.7225).abs() < 5e-4, "{}", all.lower);
    }

    #[test]
    fn quartiles_of_a_small_sample() {
        let s = Summary::of(&[4.0, 1.0, 3.0, 2.0, 5.0]).unwrap();
        assert_eq!(
            (s.min, s.q1, s.median, s.q3, s.max),
            (1.0, 2.0, 3.0, 4.0, 5.0)
        );
        assert_eq!(s.mean, 3.0);
        assert!(Summary::of(&[]).is_none());
    }
}
