//! `controls_plane/<solver>`: u(t) of every solver as a static line strip in a 2-D view,
//! t horizontal and u vertical, visible on every timeline.
//!
//! A time-series view plots against the viewer's active timeline, and the Rust blueprint API
//! of Rerun 0.36 cannot pin a view to one: on `iteration`, where the layout opens, the
//! `control/<solver>` series on `time` are not drawn. These strips are drawn whatever the
//! timeline. [`crate::series::log_control_series`] writes both.
//!
//! The strips keep their true coordinates (t in seconds, u). A 2-D view draws one unit the
//! same length on both axes, so a horizon of a few dt against u in [-3, 3] would be a thin
//! vertical sliver: the static transform at `controls_plane` flips y (2-D views are y-down)
//! and stretches t so the typical horizon is [`ASPECT`] times as wide as the u range is tall.
//! The typical horizon is the median horizon of the recording's series. A series more than
//! [`OUTLIER_FACTOR`] times longer (a best-horizon reference of 1000 steps next to paths of
//! 15) would squeeze all others into a corner of the view: it is still logged, but left out
//! of the frame and, by [`crate::ComparisonRecording`]'s layout, of the view (it stays in the
//! `control/` series). `controls_plane` itself carries the axes: u = 0 over the shown series'
//! times and t = 0 over their u range, labelled with their extents; each strip's name labels
//! one of its points, at staggered times so labels do not pile up. Transform and axes are
//! re-logged (static: the last write wins) with every series, from all series logged to that
//! recording so far.

use std::collections::BTreeMap;
use std::sync::{Mutex, PoisonError};

use rerun::{EntityPath, LineStrips2D, Points2D, RecordingStream, StoreId, Transform3D};

use crate::error::VizError;
use crate::series::Interpolation;
use crate::{paths, style};

/// Width of the typical horizon over the height of the u range, on screen.
pub const ASPECT: f64 = 1.0;

/// How far the axes extend beyond the data, as a fraction of its range.
pub const AXIS_MARGIN: f64 = 0.05;

/// A series whose horizon exceeds this many typical horizons is left out of the view.
pub const OUTLIER_FACTOR: f64 = 4.0;

/// Time and control range of one series.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SeriesExtent {
    /// How many other series were logged before this one (places its label).
    order: usize,
    t_first: f64,
    t_last: f64,
    u_min: f64,
    u_max: f64,
}

impl SeriesExtent {
    fn horizon(&self) -> f64 {
        self.t_last - self.t_first
    }
}

/// The extents of the control series of one recording, by entity path.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlaneExtents {
    series: BTreeMap<String, SeriesExtent>,
}

impl PlaneExtents {
    /// Sets the series of `entity` to `samples` (finite `(t, u)`; empty ones are ignored);
    /// returns the number of series logged before `entity` was first.
    pub fn add(&mut self, entity: &str, samples: &[(f64, f64)]) -> usize {
        let order = self
            .series
            .get(entity)
            .map_or(self.series.len(), |s| s.order);
        let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
            return order;
        };
        let (u_min, u_max) = samples
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(_, u)| {
                (lo.min(u), hi.max(u))
            });
        let extent = SeriesExtent {
            order,
            t_first: first.0,
            t_last: last.0,
            u_min,
            u_max,
        };
        self.series.insert(entity.to_owned(), extent);
        order
    }

    /// Whether a control of `solver` was logged (its strip or a component's).
    pub fn has_solver(&self, solver: &str) -> bool {
        let entity = crate::paths::controls_plane(solver).to_string();
        let below = format!("{entity}/");
        self.series
            .keys()
            .any(|e| *e == entity || e.starts_with(&below))
    }

    /// The median horizon (the lower one of an even count), 0 without series.
    pub fn typical_horizon(&self) -> f64 {
        let mut h: Vec<f64> = self.series.values().map(SeriesExtent::horizon).collect();
        h.sort_by(f64::total_cmp);
        h.get(h.len().saturating_sub(1) / 2).copied().unwrap_or(0.0)
    }

    /// Entities whose horizon exceeds [`OUTLIER_FACTOR`] typical horizons.
    pub fn outliers(&self) -> Vec<String> {
        let limit = OUTLIER_FACTOR * self.typical_horizon();
        self.series
            .iter()
            .filter(|(_, s)| s.horizon() > limit)
            .map(|(e, _)| e.clone())
            .collect()
    }

    fn shown(&self) -> impl Iterator<Item = &SeriesExtent> {
        let limit = OUTLIER_FACTOR * self.typical_horizon();
        self.series.values().filter(move |s| s.horizon() <= limit)
    }

    /// The t range of the shown series, `(0, 0)` without series.
    pub fn t_range(&self) -> (f64, f64) {
        let lo = self.shown().map(|s| s.t_first).reduce(f64::min);
        let hi = self.shown().map(|s| s.t_last).reduce(f64::max);
        (lo.unwrap_or(0.0), hi.unwrap_or(0.0))
    }

    /// The u range of the shown series, widened to include 0, never empty.
    pub fn u_range(&self) -> (f64, f64) {
        let (lo, hi) = self.shown().fold((0.0f64, 0.0f64), |(lo, hi), s| {
            (lo.min(s.u_min), hi.max(s.u_max))
        });
        if hi - lo > 1e-12 {
            (lo, hi)
        } else {
            (lo, lo + 1.0)
        }
    }

    /// Screen units per second of t, so the typical horizon is [`ASPECT`] times the u range.
    pub fn time_scale(&self) -> f64 {
        let (lo, hi) = self.u_range();
        let horizon = self.typical_horizon();
        if horizon > 0.0 {
            ASPECT * (hi - lo) / horizon
        } else {
            1.0
        }
    }
}

/// Extents of each live recording, by store id (see [`forget`]).
static EXTENTS: Mutex<BTreeMap<StoreId, PlaneExtents>> = Mutex::new(BTreeMap::new());

/// The vertices drawn for `samples`: the samples themselves ([`Interpolation::Linear`]), or a
/// staircase holding each value until the next sample's time ([`Interpolation::StepAfter`]).
pub fn strip_of(samples: &[(f64, f64)], interpolation: Interpolation) -> Vec<[f32; 2]> {
    let mut strip = Vec::with_capacity(2 * samples.len());
    let mut previous: Option<f64> = None;
    for &(t, u) in samples {
        if let (Interpolation::StepAfter, Some(held)) = (interpolation, previous)
            && held != u
        {
            strip.push([t as f32, held as f32]);
        }
        strip.push([t as f32, u as f32]);
        previous = Some(u);
    }
    strip
}

/// The sample that carries the label of the `order`-th series of `len` samples: at 1/5, 2/5,
/// 3/5 or 4/5 of the series in turn, so the labels of series of one horizon do not overlap.
pub fn label_index(order: usize, len: usize) -> usize {
    let fraction = (order % 4 + 1) as f64 / 5.0;
    (fraction * len.saturating_sub(1) as f64).round() as usize
}

/// Logs `samples` (finite, checked by the caller) as the static strip `entity` with its
/// label on a point of the strip (see [`label_index`]), then the recording's updated
/// transform and axes at `controls_plane`.
pub(crate) fn log_strip(
    rec: &RecordingStream,
    entity: EntityPath,
    label: &str,
    color_key: &str,
    samples: &[(f64, f64)],
    interpolation: Interpolation,
) -> Result<(), VizError> {
    let color = style::color_for(color_key);
    log_strip_colored(rec, entity, label, color, samples, interpolation)
}

/// [`log_strip`] in `color`.
pub(crate) fn log_strip_colored(
    rec: &RecordingStream,
    entity: EntityPath,
    label: &str,
    color: rerun::Color,
    samples: &[(f64, f64)],
    interpolation: Interpolation,
) -> Result<(), VizError> {
    if samples.is_empty() {
        return Ok(());
    }
    // A disabled stream (no store) writes nothing: no extents to keep.
    let extents = rec.store_info().map(|info| {
        let mut all = EXTENTS.lock().unwrap_or_else(PoisonError::into_inner);
        let extents = all.entry(info.store_id).or_default();
        let order = extents.add(&entity.to_string(), samples);
        (order, extents.clone())
    });
    let lines = LineStrips2D::new([strip_of(samples, interpolation)])
        .with_colors([color])
        .with_radii([style::path_radius()]);
    rec.log_static(entity.clone(), &lines)?;
    let order = extents.as_ref().map_or(0, |(order, _)| *order);
    let (t, u) = samples[label_index(order, samples.len()).min(samples.len() - 1)];
    let tag = Points2D::new([[t as f32, u as f32]])
        .with_colors([color])
        .with_radii([style::start_radius()])
        .with_labels([label]);
    rec.log_static(entity, &tag)?;
    match extents {
        Some((_, extents)) => log_frame(rec, &extents),
        None => Ok(()),
    }
}

/// The extents of the series logged so far to `rec`'s recording.
pub fn extents(rec: &RecordingStream) -> PlaneExtents {
    rec.store_info()
        .and_then(|info| {
            let all = EXTENTS.lock().unwrap_or_else(PoisonError::into_inner);
            all.get(&info.store_id).cloned()
        })
        .unwrap_or_default()
}

/// The y-flip and t-stretch, and the two axes, for `extents`.
fn log_frame(rec: &RecordingStream, extents: &PlaneExtents) -> Result<(), VizError> {
    let scale = [extents.time_scale() as f32, -1.0, 1.0];
    rec.log_static(paths::CONTROLS_PLANE, &Transform3D::from_scale(scale))?;
    let (lo, hi) = extents.u_range();
    let (t0, t1) = extents.t_range();
    // The axes overshoot the data by AXIS_MARGIN on each side: the viewer fits the view to
    // the bounding box exactly, which would cut the outermost lines in half.
    let dt = AXIS_MARGIN * (t1 - t0);
    let du = AXIS_MARGIN * (hi - lo);
    let axes = LineStrips2D::new([
        [[(t0 - dt) as f32, 0.0], [(t1 + dt) as f32, 0.0]],
        [[t0 as f32, (lo - du) as f32], [t0 as f32, (hi + du) as f32]],
    ])
    .with_colors([style::OUTLINE])
    .with_radii([style::tree_radius()])
    .with_labels([
        format!("t {} .. {} s", short(t0), short(t1)),
        format!("u {} .. {}", short(lo), short(hi)),
    ]);
    Ok(rec.log_static(paths::CONTROLS_PLANE, &axes)?)
}

/// Forgets the extents of `rec`'s recording (call when it is finished).
pub(crate) fn forget(rec: &RecordingStream) {
    if let Some(info) = rec.store_info() {
        EXTENTS
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .remove(&info.store_id);
    }
}

/// `x` with at most 3 decimals and no trailing zeros.
fn short(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staircase_holds_each_value_until_the_next_sample() {
        let s = [(0.0, 1.0), (0.5, -2.0), (1.0, -2.0), (1.5, 3.0)];
        assert_eq!(
            strip_of(&s, Interpolation::StepAfter),
            vec![
                [0.0, 1.0],
                [0.5, 1.0],
                [0.5, -2.0],
                [1.0, -2.0],
                [1.5, -2.0],
                [1.5, 3.0]
            ]
        );
        assert_eq!(strip_of(&s, Interpolation::Linear).len(), 4);
    }

    #[test]
    fn scale_follows_the_median_horizon_and_outliers_are_left_out() {
        let mut e = PlaneExtents::default();
        e.add("a", &[(0.0, -3.0), (1.4, 3.0)]);
        e.add("b", &[(0.0, 1.0), (1.5, 2.0)]);
        e.add("long", &[(0.0, -9.0), (100.0, 0.5)]);
        assert_eq!(e.typical_horizon(), 1.5);
        assert_eq!(e.outliers(), ["long"]);
        // The outlier sets neither the t nor the u range.
        assert_eq!(e.t_range(), (0.0, 1.5));
        assert_eq!(e.u_range(), (-3.0, 3.0));
        assert!((e.time_scale() * 1.5 - ASPECT * 6.0).abs() < 1e-12);
        assert_eq!(
            e.add("a", &[(0.0, -3.0), (1.4, 3.0)]),
            0,
            "a keeps its place"
        );
        assert_eq!(e.add("c", &[]), 3);
        // Logging a series again replaces it.
        e.add("long", &[(0.0, 0.0), (1.0, 0.0)]);
        assert!(e.outliers().is_empty());
        assert_eq!(e.typical_horizon(), 1.4, "median of 1.0, 1.4, 1.5");
        // Controls all zero: a unit range, so the scale stays finite.
        let mut zero = PlaneExtents::default();
        zero.add("z", &[(0.0, 0.0), (2.0, 0.0)]);
        assert_eq!(zero.u_range(), (0.0, 1.0));
        assert_eq!(zero.time_scale(), ASPECT / 2.0);
        assert_eq!(PlaneExtents::default().time_scale(), 1.0);
        assert_eq!(PlaneExtents::default().t_range(), (0.0, 0.0));
    }

    #[test]
    fn labels_of_successive_series_sit_at_different_times() {
        let at: Vec<usize> = (0..5).map(|k| label_index(k, 16)).collect();
        assert_eq!(at, [3, 6, 9, 12, 3]);
        assert_eq!(label_index(2, 1), 0);
        assert_eq!(label_index(0, 0), 0);
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(1.4000000000000001), "1.4");
        assert_eq!(short(-3.0), "-3");
        assert_eq!(short(-0.0001), "0");
        assert_eq!(short(0.0262), "0.026");
    }
}
