//! Scalar series: controls u(t) on the `time` timeline, best cost and gap on
//! `tree_iteration`, anytime curves on `iteration` and `plan_time`.
//!
//! A control series is also drawn as a static strip under `controls_plane/` (see
//! [`crate::control_plane`]), so u(t) is visible while the viewer is on `iteration`.
//!
//! Whole series go in one chunk each (`send_columns`); single points go through [`log_cost`] /
//! [`log_gap`]. Best cost and gap are step plots held to the end of the tree timeline, with a
//! marker per improvement ([`log_cost_series`]). Each series entity also gets a static
//! `SeriesLines` style (legend name, colour, interpolation).

use rerun::components::{InterpolationMode, MarkerShape};
use rerun::log::TimeColumn;
use rerun::{EntityPath, RecordingStream, Scalars, SeriesLines, SeriesPoints};

use crate::error::VizError;
use crate::geometry::invalid;
use crate::timeline::{at_tree_iteration, saturating_i64, send_at};
use crate::{control_plane, paths, style};

/// How the viewer joins consecutive samples of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight segments (a continuous control, e.g. Pontryagin's).
    Linear,
    /// Hold each value until the next sample (piecewise-constant controls, best cost).
    StepAfter,
}

impl From<Interpolation> for InterpolationMode {
    fn from(i: Interpolation) -> Self {
        match i {
            Interpolation::Linear => Self::Linear,
            Interpolation::StepAfter => Self::StepAfter,
        }
    }
}

/// Samples `(t_k, u_k)` of a zero-order-hold control `u_0 .. u_{N-1}` with step `dt`, plus
/// `(N dt, u_{N-1})` so a [`Interpolation::StepAfter`] plot shows the last step's full width.
pub fn zoh_samples(dt: f64, controls: &[f64]) -> Vec<(f64, f64)> {
    let mut samples: Vec<(f64, f64)> = controls
        .iter()
        .enumerate()
        .map(|(k, u)| (k as f64 * dt, *u))
        .collect();
    if let Some(&last) = controls.last() {
        samples.push((controls.len() as f64 * dt, last));
    }
    samples
}

/// `control/<solver>`: u(t) of a solver, one sample per `(t seconds, u)`, on `time`; and
/// the same samples as the static strip `controls_plane/<solver>`.
pub fn log_control_series(
    rec: &RecordingStream,
    solver: &str,
    samples: &[(f64, f64)],
    interpolation: Interpolation,
) -> Result<(), VizError> {
    let entities = [paths::control(solver), paths::controls_plane(solver)];
    log_time_series(rec, entities, solver, solver, samples, interpolation)
}

/// `control/<solver>/u<k>`: component `k` of a multi-input control, on `time`; and the
/// static strip `controls_plane/<solver>/u<k>`.
pub fn log_control_component_series(
    rec: &RecordingStream,
    solver: &str,
    k: usize,
    samples: &[(f64, f64)],
    interpolation: Interpolation,
) -> Result<(), VizError> {
    let label = format!("{solver} u{k}");
    let entities = [
        paths::control_component(solver, k),
        paths::controls_plane_component(solver, k),
    ];
    log_time_series(rec, entities, &label, solver, samples, interpolation)
}

/// `control/<planner>/polished` (`…/polished/u<k>` per component of a multi-input control):
/// u(t) of a planner's polished path, `components[k]` the k-th input per step of `dt`, in the
/// planner's polished colour, named `<planner> polished`; and the same as static strips under
/// `controls_plane/<planner>/polished`.
pub fn log_polished_control_series(
    rec: &RecordingStream,
    planner: &str,
    components: &[Vec<f64>],
    dt: f64,
) -> Result<(), VizError> {
    let series = paths::polished_child(&paths::control(planner));
    let plane = paths::polished_child(&paths::controls_plane(planner));
    let label = format!("{planner} polished");
    let color = style::polished_color(planner);
    for (k, u) in components.iter().enumerate() {
        let (entities, label) = match components.len() {
            1 => ([series.clone(), plane.clone()], label.clone()),
            _ => {
                let part = |e: &EntityPath| {
                    e.join(&EntityPath::new(vec![rerun::EntityPathPart::new(format!(
                        "u{k}"
                    ))]))
                };
                ([part(&series), part(&plane)], format!("{label} u{k}"))
            }
        };
        let samples = zoh_samples(dt, u);
        let [entity, strip] = entities;
        check_finite(&entity, samples.iter().flat_map(|(t, u)| [*t, *u]))?;
        let style = SeriesLines::new()
            .with_names([label.as_str()])
            .with_colors([color])
            .with_widths([style::SERIES_WIDTH])
            .with_interpolation_mode(Interpolation::StepAfter);
        rec.log_static(entity.clone(), &style)?;
        let times = TimeColumn::new_duration_secs(paths::TIME, samples.iter().map(|(t, _)| *t));
        let values = Scalars::new(samples.iter().map(|(_, u)| *u)).columns_of_unit_batches()?;
        rec.send_columns(entity, [times], values)?;
        control_plane::log_strip_colored(
            rec,
            strip,
            &label,
            color,
            &samples,
            Interpolation::StepAfter,
        )?;
    }
    Ok(())
}

/// `cost/<planner>/polished` and `gap/<planner>/polished`: the cost and the gap of a planner's
/// polished path, one diamond each at `iteration` (the planner's last) of `tree_iteration`,
/// in its polished colour; no gap without one.
pub fn log_polished_markers(
    rec: &RecordingStream,
    planner: &str,
    iteration: u64,
    cost: f64,
    gap: Option<f64>,
) -> Result<(), VizError> {
    let series = [
        (paths::cost(planner), Some(cost)),
        (paths::gap(planner), gap),
    ];
    for (parent, value) in series {
        let Some(value) = value else { continue };
        let entity = paths::polished_child(&parent);
        check_finite(&entity, [value])?;
        let style = SeriesPoints::new()
            .with_names([format!("{planner} polished")])
            .with_colors([style::polished_color(planner)])
            .with_markers([MarkerShape::Diamond])
            .with_marker_sizes([style::MARKER_SIZE * 1.5]);
        rec.log_static(entity.clone(), &style)?;
        send_tree_iteration_column(rec, entity, &[(iteration, value)])?;
    }
    Ok(())
}

/// `cost/<planner>`: the best cost at each improvement `(iteration, J)`, held as a step plot
/// to `end` (the end of the tree timeline; ignored if not after the last improvement), on
/// `tree_iteration`; and a marker per improvement (see [`log_improvement_series`]).
pub fn log_cost_series(
    rec: &RecordingStream,
    planner: &str,
    improvements: &[(u64, f64)],
    end: u64,
) -> Result<(), VizError> {
    log_improvement_series(rec, paths::cost(planner), planner, improvements, end)
}

/// `gap/<planner>`: the gap to the reference at each improvement, held to `end`, with a
/// marker per improvement (see [`log_cost_series`]).
pub fn log_gap_series(
    rec: &RecordingStream,
    planner: &str,
    improvements: &[(u64, f64)],
    end: u64,
) -> Result<(), VizError> {
    log_improvement_series(rec, paths::gap(planner), planner, improvements, end)
}

/// The step series `entity` on `tree_iteration`: `improvements` (sorted by iteration) and
/// the last value again at `end` if that is later, so the line runs flat to the end of the
/// timeline; and the same improvements as points of `<entity>/improvements`
/// ([`paths::improvements`]), so a planner that stops at its first solution (one sample, no
/// line to draw) still shows as a marker. Both take the planner's colour.
pub fn log_improvement_series(
    rec: &RecordingStream,
    entity: EntityPath,
    planner: &str,
    improvements: &[(u64, f64)],
    end: u64,
) -> Result<(), VizError> {
    check_finite(&entity, improvements.iter().map(|(_, v)| *v))?;
    let Some(&(last, value)) = improvements.last() else {
        return Ok(());
    };
    let mut held = improvements.to_vec();
    if end > last {
        held.push((end, value));
    }
    log_iteration_series(rec, entity.clone(), planner, &held)?;
    let markers = paths::improvements(&entity);
    let style = SeriesPoints::new()
        .with_names([format!("{planner} (improvements)")])
        .with_colors([style::color_for(planner)])
        .with_markers([MarkerShape::Circle])
        .with_marker_sizes([style::MARKER_SIZE]);
    rec.log_static(markers.clone(), &style)?;
    send_tree_iteration_column(rec, markers, improvements)
}

/// One line of an anytime curve (see [`paths::anytime`]) as `(iteration, value)` samples on
/// `iteration`, or `(seconds, value)` on `plan_time` when `kind` is [`paths::ANYTIME_COST_TIME`]; non-finite
/// samples (no median yet) are left out. Styled with the planner's colour: the median a
/// [`style::SERIES_WIDTH`] line, any other `stat` (a percentile of the trials, e.g. `p2.5`) a
/// thin translucent one named `<planner> <stat> of trials`, so the band's edges do not read
/// as two more curves.
pub fn log_anytime_series(
    rec: &RecordingStream,
    kind: &str,
    experiment: &str,
    planner: &str,
    stat: &str,
    samples: &[(f64, f64)],
) -> Result<(), VizError> {
    let entity = paths::anytime(kind, experiment, planner, stat);
    let kept: Vec<(f64, f64)> = samples
        .iter()
        .copied()
        .filter(|(x, v)| x.is_finite() && v.is_finite())
        .collect();
    if kept.is_empty() {
        return Ok(());
    }
    let color = style::color_for(planner);
    let (label, color, width) = if stat == "median" {
        (planner.to_string(), color, style::SERIES_WIDTH)
    } else {
        (
            format!("{planner} {stat} of trials"),
            style::with_alpha(color, style::BAND_ALPHA),
            style::BAND_WIDTH,
        )
    };
    let style = SeriesLines::new()
        .with_names([label])
        .with_colors([color])
        .with_widths([width])
        .with_interpolation_mode(Interpolation::StepAfter);
    rec.log_static(entity.clone(), &style)?;
    let times = if kind == paths::ANYTIME_COST_TIME {
        TimeColumn::new_duration_secs(paths::PLAN_TIME, kept.iter().map(|(t, _)| *t))
    } else {
        TimeColumn::new_sequence(
            paths::ITERATION,
            kept.iter().map(|(i, _)| saturating_i64(*i as u64)),
        )
    };
    let values = Scalars::new(kept.iter().map(|(_, v)| *v)).columns_of_unit_batches()?;
    Ok(rec.send_columns(entity, [times], values)?)
}

/// One point of `cost/<planner>` at `iteration` on `tree_iteration` (style it once with
/// [`style_iteration_series`]).
pub fn log_cost(
    rec: &RecordingStream,
    planner: &str,
    iteration: u64,
    cost: f64,
) -> Result<(), VizError> {
    log_scalar(rec, paths::cost(planner), iteration, cost)
}

/// One point of `gap/<planner>` at `iteration` on `tree_iteration` (style it once with
/// [`style_iteration_series`]).
pub fn log_gap(
    rec: &RecordingStream,
    planner: &str,
    iteration: u64,
    gap: f64,
) -> Result<(), VizError> {
    log_scalar(rec, paths::gap(planner), iteration, gap)
}

/// Static legend name, colour and step interpolation for `cost/<planner>` and `gap/<planner>`.
pub fn style_iteration_series(rec: &RecordingStream, planner: &str) -> Result<(), VizError> {
    for entity in [paths::cost(planner), paths::gap(planner)] {
        log_style(rec, entity, planner, planner, Interpolation::StepAfter)?;
    }
    Ok(())
}

fn log_style(
    rec: &RecordingStream,
    entity: EntityPath,
    label: &str,
    color_key: &str,
    interpolation: Interpolation,
) -> Result<(), VizError> {
    let style = SeriesLines::new()
        .with_names([label])
        .with_colors([style::color_for(color_key)])
        .with_widths([style::SERIES_WIDTH])
        .with_interpolation_mode(interpolation);
    Ok(rec.log_static(entity, &style)?)
}

fn check_finite(
    entity: &EntityPath,
    values: impl IntoIterator<Item = f64>,
) -> Result<(), VizError> {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(v) => Err(invalid(
            &entity.to_string(),
            format!("non-finite value {v}"),
        )),
        None => Ok(()),
    }
}

/// The series `entity` on `time`, and the static strip `plane` of the same samples.
fn log_time_series(
    rec: &RecordingStream,
    [entity, plane]: [EntityPath; 2],
    label: &str,
    color_key: &str,
    samples: &[(f64, f64)],
    interpolation: Interpolation,
) -> Result<(), VizError> {
    check_finite(&entity, samples.iter().flat_map(|(t, u)| [*t, *u]))?;
    log_style(rec, entity.clone(), label, color_key, interpolation)?;
    let times = TimeColumn::new_duration_secs(paths::TIME, samples.iter().map(|(t, _)| *t));
    let values = Scalars::new(samples.iter().map(|(_, u)| *u)).columns_of_unit_batches()?;
    rec.send_columns(entity, [times], values)?;
    control_plane::log_strip(rec, plane, label, color_key, samples, interpolation)
}

fn log_iteration_series(
    rec: &RecordingStream,
    entity: EntityPath,
    planner: &str,
    samples: &[(u64, f64)],
) -> Result<(), VizError> {
    check_finite(&entity, samples.iter().map(|(_, v)| *v))?;
    log_style(
        rec,
        entity.clone(),
        planner,
        planner,
        Interpolation::StepAfter,
    )?;
    send_tree_iteration_column(rec, entity, samples)
}

/// `samples` as one chunk of scalars of `entity` on `tree_iteration`.
fn send_tree_iteration_column(
    rec: &RecordingStream,
    entity: EntityPath,
    samples: &[(u64, f64)],
) -> Result<(), VizError> {
    let times = TimeColumn::new_sequence(
        paths::TREE_ITERATION,
        samples.iter().map(|(i, _)| saturating_i64(*i)),
    );
    let values = Scalars::new(samples.iter().map(|(_, v)| *v)).columns_of_unit_batches()?;
    Ok(rec.send_columns(entity, [times], values)?)
}

fn log_scalar(
    rec: &RecordingStream,
    entity: EntityPath,
    iteration: u64,
    value: f64,
) -> Result<(), VizError> {
    check_finite(&entity, [value])?;
    send_at(
        rec,
        entity,
        at_tree_iteration(iteration),
        &Scalars::single(value),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_samples_hold_the_last_control_to_the_horizon() {
        let s = zoh_samples(0.5, &[1.0, -2.0, 3.0]);
        assert_eq!(s, vec![(0.0, 1.0), (0.5, -2.0), (1.0, 3.0), (1.5, 3.0)]);
        assert!(zoh_samples(0.1, &[]).is_empty());
    }
}
