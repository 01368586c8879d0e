//! Summary statistics used by the experiment tables and reports.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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

/// [`quantile_sorted`] that also holds for infinite values: a quantile that falls on (or
/// between two equal) infinite order statistics is that infinity, not NaN.
fn quantile_sorted_inf(v: &[f64], q: f64) -> f64 {
    let h = (v.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    if lo == hi || v[lo] == v[hi] {
        v[lo]
    } else {
        quantile_sorted(v, q)
    }
}

/// Resamples of every bootstrap interval in the tables and figures.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Seed of every bootstrap interval in the tables and figures: a report's intervals are
/// the same in every run.
pub const BOOTSTRAP_SEED: u64 = 0xB007_5EED;

/// A sample median with its percentile-bootstrap confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MedianInterval {
    /// Sample size.
    pub n: usize,
    /// The sample median (type-7 quantile; +inf when more than half the values are +inf).
    pub median: f64,
    /// Lower end of the interval.
    pub lower: f64,
    /// Upper end of the interval (+inf when that many resamples have an infinite median).
    pub upper: f64,
    /// Confidence level, e.g. 0.95.
    pub level: f64,
    /// Bootstrap resamples drawn.
    pub resamples: usize,
}

/// The medians of `resamples` bootstrap resamples of `values` (non-empty), sorted.
///
/// Resample indices come from a ChaCha8 generator seeded with `seed`, so the result is the
/// same on every machine. One buffer is reused for all resamples.
fn resampled_medians(values: &[f64], resamples: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut buf = vec![0.0; values.len()];
    let mut medians = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        for b in buf.iter_mut() {
            *b = values[rng.random_range(0..values.len())];
        }
        buf.sort_by(f64::total_cmp);
        medians.push(quantile_sorted_inf(&buf, 0.5));
    }
    medians.sort_by(f64::total_cmp);
    medians
}

/// The median of `values` with a two-sided percentile-bootstrap interval at `level`
/// (e.g. 0.95) from `resamples` resamples drawn with `seed`.
///
/// Values may be +inf (a trial without a solution): the median and the interval's ends are
/// then infinite where the resamples say so. None when `values` is empty, `resamples` is
/// zero, `level` is outside (0, 1) or a value is NaN.
pub fn bootstrap_median(
    values: &[f64],
    resamples: usize,
    level: f64,
    seed: u64,
) -> Option<MedianInterval> {
    if values.is_empty() || resamples == 0 || !(level > 0.0 && level < 1.0) {
        return None;
    }
    if values.iter().any(|v| v.is_nan()) {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let medians = resampled_medians(values, resamples, seed);
    let tail = (1.0 - level) / 2.0;
    Some(MedianInterval {
        n: values.len(),
        median: quantile_sorted_inf(&sorted, 0.5),
        lower: quantile_sorted_inf(&medians, tail),
        upper: quantile_sorted_inf(&medians, 1.0 - tail),
        level,
        resamples,
    })
}

/// [`bootstrap_median`] with the report's settings: 95%, [`BOOTSTRAP_RESAMPLES`] resamples,
/// [`BOOTSTRAP_SEED`].
pub fn median_ci95(values: &[f64]) -> Option<MedianInterval> {
    bootstrap_median(values, BOOTSTRAP_RESAMPLES, 0.95, BOOTSTRAP_SEED)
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

    /// P(median of a resample of n distinct values <= x_(k)) for odd n: at least (n+1)/2 of
    /// the n draws are among the k smallest, a binomial tail with p = k / n.
    fn exact_median_cdf(n: usize, k: usize) -> f64 {
        let p = k as f64 / n as f64;
        let choose = |n: usize, r: usize| -> f64 {
            (0..r).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
        };
        (n.div_ceil(2)..=n)
            .map(|r| choose(n, r) * p.powi(r as i32) * (1.0 - p).powi((n - r) as i32))
            .sum()
    }

    #[test]
    fn bootstrap_medians_follow_the_exact_binomial_distribution() {
        // n = 7 distinct values: the bootstrap median is an order statistic whose law is
        // known exactly; 20 000 resamples match it to a few standard errors (sd <= 0.0036).
        let values = [3.0, 1.0, 4.0, 1.5, 9.0, 2.6, 5.3];
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let medians = resampled_medians(&values, 20_000, 11);
        for k in 1..7 {
            let below = medians.iter().filter(|m| **m <= sorted[k - 1]).count() as f64;
            let frac = below / medians.len() as f64;
            let exact = exact_median_cdf(7, k);
            assert!((frac - exact).abs() < 0.015, "k {k}: {frac} vs {exact}");
        }
    }

    #[test]
    fn bootstrap_interval_contains_the_median_is_seeded_and_narrows_with_n() {
        // Stratified samples of the standard exponential (quantiles (i + 1/2) / n).
        let sample = |n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| -(1.0 - (i as f64 + 0.5) / n as f64).ln())
                .collect()
        };
        let small = median_ci95(&sample(11)).unwrap();
        let large = median_ci95(&sample(401)).unwrap();
        for ci in [small, large] {
            assert!(ci.lower <= ci.median && ci.median <= ci.upper, "{ci:?}");
            // The population median is ln 2.
            assert!(ci.lower < 2f64.ln() && 2f64.ln() < ci.upper, "{ci:?}");
        }
        // The width falls like 1 / sqrt(n): about 6x from 11 to 401 values.
        let (ws, wl) = (small.upper - small.lower, large.upper - large.lower);
        assert!(wl < ws / 3.0, "{ws} vs {wl}");
        // Deterministic for a seed, different for another.
        assert_eq!(median_ci95(&sample(11)), Some(small));
        let v = sample(401);
        assert_eq!(resampled_medians(&v, 500, 3), resampled_medians(&v, 500, 3));
        assert_ne!(resampled_medians(&v, 500, 3), resampled_medians(&v, 500, 4));
    }

    #[test]
    fn bootstrap_handles_ties_infinities_and_bad_input() {
        let same = median_ci95(&[2.0; 5]).unwrap();
        assert_eq!((same.lower, same.median, same.upper), (2.0, 2.0, 2.0));
        // {0, 1}: resample medians are 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4.
        let two = median_ci95(&[0.0, 1.0]).unwrap();
        assert_eq!((two.lower, two.median, two.upper), (0.0, 0.5, 1.0));
        // 4 of 10 unsolved (+inf): finite median, but the upper end is unbounded.
        let mut v = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        v.extend([f64::INFINITY; 4]);
        let ci = median_ci95(&v).unwrap();
        assert_eq!(ci.median, 5.5);
        assert!(ci.lower.is_finite() && ci.upper == f64::INFINITY, "{ci:?}");
        assert!(median_ci95(&[]).is_none());
        assert!(median_ci95(&[1.0, f64::NAN]).is_none());
        assert!(bootstrap_median(&[1.0], 10, 1.0, 0).is_none());
    }
}
