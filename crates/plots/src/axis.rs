//! One concrete plotters coordinate for every axis of this crate: linear or logarithmic, with
//! tick positions and labels chosen here (plotters' own log ticks give a single label on a
//! range narrower than a decade, which is the usual case for gap ratios).

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use std::ops::Range;

/// How many major ticks an axis aims for.
const TARGET_TICKS: usize = 6;

/// An axis range with its ticks. Built only from a finite, non-empty range (`lo < hi`, and
/// `lo > 0` for a log axis): [`Axis::linear`] and [`Axis::log`] enforce that by widening.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    major: Vec<f64>,
    minor: Vec<f64>,
    /// Decimals for labels of a linear axis (None: general format).
    decimals: Option<usize>,
    /// Label powers of ten as 10ⁿ (a log axis spanning several decades).
    pow10_labels: bool,
}

/// Makes `lo..hi` finite and of non-zero width: a point becomes a unit-wide interval around
/// it (scaled to the value's magnitude), NaN ends become 0..1.
pub(crate) fn nondegenerate(lo: f64, hi: f64) -> (f64, f64) {
    let (mut lo, mut hi) = if lo.is_finite() && hi.is_finite() {
        (lo.min(hi), lo.max(hi))
    } else if lo.is_finite() {
        (lo, lo)
    } else if hi.is_finite() {
        (hi, hi)
    } else {
        (0.0, 1.0)
    };
    // Keep the width finite: beyond ±1e300 the subtraction would overflow.
    (lo, hi) = (lo.clamp(-1e300, 1e300), hi.clamp(-1e300, 1e300));
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= scale * 1e-12 || hi - lo < f64::MIN_POSITIVE * 1e6 {
        let half = if scale > 0.0 {
            0.5 * scale.max(1e-9)
        } else {
            0.5
        };
        let mid = 0.5 * (lo + hi);
        lo = mid - half;
        hi = mid + half;
    }
    (lo, hi)
}

/// Pads a linear range by `frac` of its width on each side (after making it non-degenerate).
pub(crate) fn pad_linear(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let (lo, hi) = nondegenerate(lo, hi);
    let w = hi - lo;
    (lo - frac * w, hi + frac * w)
}

/// Pads a positive range by `frac` of its width in log space on each side. Non-positive or
/// non-finite ends are replaced so the result is always `0 < lo < hi`.
pub(crate) fn pad_log(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    let (lo, hi) = match (ok(lo), ok(hi)) {
        (true, true) => (lo.min(hi), lo.max(hi)),
        (true, false) => (lo, lo),
        (false, true) => (hi, hi),
        (false, false) => (1.0, 1.0),
    };
    let (llo, lhi) = (lo.log10(), hi.log10());
    let (llo, lhi) = if lhi - llo < 1e-9 {
        (llo - 0.05, lhi + 0.05)
    } else {
        (llo, lhi)
    };
    let w = lhi - llo;
    (10f64.powf(llo - frac * w), 10f64.powf(lhi + frac * w))
}

/// The "nice" step (1, 2 or 5 times a power of ten) nearest to `raw`.
fn nice_step(raw: f64) -> f64 {
    let exp = raw.log10().floor();
    let base = 10f64.powf(exp);
    let m = raw / base;
    let nice = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * base
}

/// Multiples of `step` inside `lo..=hi` (with a little slack for rounding).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let eps = step * 1e-9;
    let first = ((lo - eps) / step).ceil() as i64;
    let last = ((hi + eps) / step).floor() as i64;
    if last < first || last - first > 10_000 {
        return Vec::new();
    }
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            // Snap -0 and near-zero noise to 0 so a label never reads "-0".
            if v.abs() < eps { 0.0 } else { v }
        })
        .collect()
}

impl Axis {
    /// A linear axis over `lo..hi` (made non-degenerate first).
    pub(crate) fn linear(lo: f64, hi: f64) -> Self {
        let (lo, hi) = nondegenerate(lo, hi);
        let step = nice_step((hi - lo) / TARGET_TICKS as f64);
        let major = multiples(lo, hi, step);
        let minor_step = step
            / if (step / 10f64.powf(step.log10().floor()) - 2.0).abs() < 0.1 {
                4.0
            } else {
                5.0
            };
        let minor = multiples(lo, hi, minor_step)
            .into_iter()
            .filter(|v| !major.iter().any(|m| (m - v).abs() < minor_step * 1e-6))
            .collect();
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        Axis {
            lo,
            hi,
            log: false,
            major,
            minor,
            decimals: Some(decimals.min(12)),
            pow10_labels: false,
        }
    }

    /// A base-10 logarithmic axis over `lo..hi` (made positive and non-degenerate first).
    pub(crate) fn log(lo: f64, hi: f64) -> Self {
        let (lo, hi) = if lo > 0.0 && hi > lo && lo.is_finite() && hi.is_finite() {
            (lo, hi)
        } else {
            pad_log(lo, hi, 0.0)
        };
        let decades = hi.log10() - lo.log10();
        let (major, minor) = if decades >= 1.0 {
            let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
            let mut major = Vec::new();
            let mut minor = Vec::new();
            let majors_at: &[f64] = if decades <= 2.5 {
                &[1.0, 2.0, 5.0]
            } else {
                &[1.0]
            };
            let thin = ((decades / TARGET_TICKS as f64).ceil() as i32).max(1);
            for k in k0..=k1 {
                let p = 10f64.powi(k);
                for m in 1..10 {
                    let v = m as f64 * p;
                    if v < lo * (1.0 - 1e-9) || v > hi * (1.0 + 1e-9) {
                        continue;
                    }
                    let is_major = if decades <= 2.5 {
                        majors_at.contains(&(m as f64))
                    } else {
                        m == 1 && k.rem_euclid(thin) == 0
                    };
                    if is_major {
                        major.push(v);
                    } else if thin == 1 || m == 1 {
                        minor.push(v);
                    }
                }
            }
            cover_ends(&mut major, lo, hi);
            minor.retain(|v| !major.iter().any(|m| (m / v - 1.0).abs() < 1e-9));
            (major, minor)
        } else {
            // Less than a decade: linear ticks read better, and they are still exact positions.
            let lin = Axis::linear(lo, hi);
            let major: Vec<f64> = lin.major.into_iter().filter(|v| *v > 0.0).collect();
            let minor: Vec<f64> = lin.minor.into_iter().filter(|v| *v > 0.0).collect();
            (major, minor)
        };
        Axis {
            lo,
            hi,
            log: true,
            major,
            minor,
            decimals: None,
            pow10_labels: decades > 2.5,
        }
    }

    /// The same axis with no ticks, grid lines or labels (for category rows).
    pub(crate) fn without_ticks(mut self) -> Self {
        self.major.clear();
        self.minor.clear();
        self
    }

    /// The axis range.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn bounds(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// The major tick positions (where labels go).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn major_ticks(&self) -> &[f64] {
        &self.major
    }

    /// Where `v` lies on the axis, 0 at `lo` and 1 at `hi` (NaN for a non-positive value on
    /// a log axis).
    fn frac(&self, v: f64) -> f64 {
        if self.log {
            if v <= 0.0 {
                return f64::NAN;
            }
            (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// The text of a tick label at `v`.
    pub(crate) fn label(&self, v: f64) -> String {
        if self.pow10_labels && v > 0.0 {
            let k = v.log10().round();
            if (v / 10f64.powf(k) - 1.0).abs() < 1e-9 {
                return power_of_ten(k as i32);
            }
        }
        match self.decimals {
            Some(d) if v.abs() < 1e6 => format!("{v:.d$}"),
            _ => format_general(v),
        }
    }
}

/// Adds a labelled tick near an end of a log axis that has none within 8% of its span
/// (e.g. 0.3 on 0.24..3.2, where the 1-2-5 ticks start at 0.5): the value with one
/// significant digit nearest to the end inside the range, if it is at least 6% of the span
/// from the next tick (so labels do not collide).
fn cover_ends(major: &mut Vec<f64>, lo: f64, hi: f64) {
    let (llo, lhi) = (lo.log10(), hi.log10());
    let span = lhi - llo;
    let one_digit = |v: f64, up: bool| {
        let k = v.log10().floor() as i32;
        // Divide by a positive power of ten where possible: 3 / 10 is 0.3, 3 * 0.1 is not.
        let m = if k < 0 {
            v * 10f64.powi(-k)
        } else {
            v / 10f64.powi(k)
        };
        let m = if up {
            (m * (1.0 - 1e-12)).ceil()
        } else {
            (m * (1.0 + 1e-12)).floor()
        };
        if k < 0 {
            m / 10f64.powi(-k)
        } else {
            m * 10f64.powi(k)
        }
    };
    let far = |a: f64, b: f64| (a.log10() - b.log10()).abs() >= 0.06 * span;
    if major.first().is_none_or(|m| m.log10() - llo > 0.08 * span) {
        let c = one_digit(lo, true);
        if c <= hi && major.first().is_none_or(|m| far(*m, c)) {
            major.insert(0, c);
        }
    }
    if major.last().is_none_or(|m| lhi - m.log10() > 0.08 * span) {
        let c = one_digit(hi, false);
        if c >= lo && major.last().is_none_or(|m| far(*m, c)) {
            major.push(c);
        }
    }
}

/// "10" with the exponent in superscript digits, e.g. 10³, 10⁻².
fn power_of_ten(k: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if k < 0 {
        s.push('⁻');
    }
    for d in k.unsigned_abs().to_string().bytes() {
        s.push(SUP[usize::from(d - b'0')]);
    }
    s
}

/// A compact label for any value: up to 4 significant digits, scientific outside 1e-3..1e5.
pub(crate) fn format_general(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.3e}");
        // 1.000e4 -> 1e4, 2.500e-4 -> 2.5e-4
        if let Some((mant, exp)) = s.split_once('e') {
            let mant = mant.trim_end_matches('0').trim_end_matches('.');
            return format!("{mant}e{exp}");
        }
        return s;
    }
    let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let f = self.frac(*value);
        if !f.is_finite() {
            return limit.0;
        }
        // Far outside values are pinned a few plot widths away: no overflow, still off-plot.
        let f = f.clamp(-4.0, 5.0);
        (f64::from(limit.0) + f64::from(limit.1 - limit.0) * f).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice_and_inside() {
        let a = Axis::linear(-0.13, 2.07);
        assert_eq!(a.major_ticks(), &[0.0, 0.5, 1.0, 1.5, 2.0]);
        assert_eq!(a.label(0.5), "0.5");
        assert_eq!(a.label(0.0), "0.0");
    }

    #[test]
    fn degenerate_ranges_are_widened() {
        let a = Axis::linear(3.0, 3.0);
        let (lo, hi) = a.bounds();
        assert!(lo < 3.0 && hi > 3.0);
        let huge = Axis::linear(-f64::MAX, f64::MAX);
        assert!(huge.major_ticks().iter().all(|v| v.is_finite()));
        assert!(!huge.major_ticks().is_empty());
        let tiny = Axis::linear(1e-300, 1e-300);
        assert!(tiny.major_ticks().iter().all(|v| v.is_finite()));
        let b = Axis::linear(f64::NAN, f64::NAN);
        assert_eq!(b.bounds(), (0.0, 1.0));
        let c = Axis::log(0.0, -1.0);
        let (lo, hi) = c.bounds();
        assert!(lo > 0.0 && hi > lo);
    }

    #[test]
    fn log_ticks_for_wide_and_narrow_ranges() {
        let a = Axis::log(1.0, 1e4);
        assert_eq!(a.major_ticks(), &[1.0, 10.0, 100.0, 1000.0, 10000.0]);
        assert_eq!(a.label(1e4), "10⁴");
        assert_eq!(a.label(1.0), "10⁰");
        assert_eq!(Axis::log(1e-3, 1.0).label(1e-2), "10⁻²");
        // 1-2-5 ticks alone would start at 0.5 on 0.24..3.2: an end tick covers the data.
        let c = Axis::log(0.24, 3.2);
        assert_eq!(c.major_ticks().first(), Some(&0.3), "{:?}", c.major_ticks());
        assert_eq!(c.label(0.3), "0.3");
        let d = Axis::log(0.016, 3.4);
        assert!(d.major_ticks()[0] <= 0.02, "{:?}", d.major_ticks());
        assert!(
            *d.major_ticks().last().unwrap() >= 3.0,
            "{:?}",
            d.major_ticks()
        );
        let b = Axis::log(0.95, 1.6);
        assert!(b.major_ticks().len() >= 3, "{:?}", b.major_ticks());
    }

    #[test]
    fn mapping_ends_and_middle() {
        let a = Axis::linear(0.0, 10.0);
        assert_eq!(a.map(&0.0, (100, 500)), 100);
        assert_eq!(a.map(&10.0, (100, 500)), 500);
        assert_eq!(a.map(&5.0, (500, 100)), 300);
        assert_eq!(a.map(&f64::NAN, (100, 500)), 100);
        assert_eq!(a.map(&1e300, (100, 500)), 100 + 5 * 400);
        let l = Axis::log(1.0, 100.0);
        assert_eq!(l.map(&10.0, (0, 200)), 100);
    }

    #[test]
    fn general_format() {
        assert_eq!(format_general(1234.6), "1235");
        assert_eq!(format_general(1.25), "1.25");
        assert_eq!(format_general(2.5e-4), "2.5e-4");
        assert_eq!(format_general(100000.0), "1e5");
    }
}
