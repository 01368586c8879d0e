//! Obstacles in the phase plane and the checked states of the best paths.
//!
//! * `phase/obstacles/<name>` (static): an obstacle whose `axes` are the plane's (in either
//!   order: its coordinates are swapped when they are reversed), as a closed outline over a
//!   hatch of horizontal chords that reads as a fill (Rerun's 2-D views draw no filled
//!   polygons), its name as the label, under the tree ([`style::OBSTACLE_DRAW_ORDER`]).
//!   Obstacles of other planes are not drawn: [`elsewhere_markdown`] lists them for the
//!   summary. The outline is in the raw state coordinates (the collision rule does not wrap
//!   angles), so on a wrapped angle axis it is where the rule puts it.
//! * `phase/checked/<planner>` (on `tree_iteration`): the states at the checked instants
//!   strictly between the knots of each best path (see `ocp::CollisionChecker`), as points
//!   logged with the path; see [`crate::TreeRecorder::with_checker`].
//!
//! Nothing is logged for a problem without obstacles.

use std::collections::BTreeSet;
use std::sync::{Mutex, PoisonError};

use ocp::{Obstacle, Obstacles};
use rerun::log::TimeColumn;
use rerun::{LineStrips2D, Points2D, RecordingStream, StoreId};

use crate::error::VizError;
use crate::geometry::{Point, all_to_f32, invalid};
use crate::observer::Axes;
use crate::timeline::saturating_i64;
use crate::tree::Strip;
use crate::{paths, style};

/// Points on the circle of a disc's outline.
pub const DISC_SIDES: usize = 64;

/// Horizontal chords of the hatch that fills an obstacle's outline.
pub const FILL_CHORDS: usize = 40;

/// The recordings that an obstacle was drawn in (see [`drawn_in`]).
static DRAWN: Mutex<BTreeSet<StoreId>> = Mutex::new(BTreeSet::new());

/// Whether [`log_obstacle`] drew an obstacle in `rec`'s recording (the layout then shows the
/// obstacles in the best-horizon view too).
pub fn drawn_in(rec: &RecordingStream) -> bool {
    rec.store_info().is_some_and(|info| {
        DRAWN
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .contains(&info.store_id)
    })
}

/// Drops what was kept for `rec`'s recording (when the recording is finished or dropped).
pub(crate) fn forget(rec: &RecordingStream) {
    if let Some(info) = rec.store_info() {
        DRAWN
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .remove(&info.store_id);
    }
}

/// The outline of `obstacle` (closed, a disc by [`DISC_SIDES`] points) in the plane of
/// `axes`: its coordinates as they are when its axes are `(axes.x, axes.y)`, swapped when they
/// are `(axes.y, axes.x)`; `None` when it lives in another plane.
pub fn outline_in_plane(obstacle: &Obstacle, axes: Axes) -> Option<Vec<Point>> {
    let outline = obstacle.outline(DISC_SIDES);
    match obstacle.axes {
        [a, b] if [a, b] == [axes.x, axes.y] => Some(outline),
        [a, b] if [b, a] == [axes.x, axes.y] => {
            Some(outline.into_iter().map(|[p, q]| [q, p]).collect())
        }
        _ => None,
    }
}

/// The horizontal chords `[left, right]` of the convex polygon `outline` at `count` evenly
/// spaced heights (the middles of `count` equal bands of its height); none for a polygon
/// without height.
pub fn fill_chords(outline: &[Point], count: usize) -> Vec<[Point; 2]> {
    let (lo, hi) = outline
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[1]), hi.max(p[1]))
        });
    if outline.len() < 3 || lo >= hi || !(hi - lo).is_finite() {
        return Vec::new();
    }
    (0..count)
        .filter_map(|k| {
            let y = lo + (hi - lo) * (k as f64 + 0.5) / count as f64;
            let mut span = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..outline.len() {
                let (a, b) = (outline[i], outline[(i + 1) % outline.len()]);
                if a[1] == b[1] || (a[1] - y) * (b[1] - y) > 0.0 {
                    continue;
                }
                let x = a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                span = (span.0.min(x), span.1.max(x));
            }
            (span.0 <= span.1).then_some([[span.0, y], [span.1, y]])
        })
        .collect()
}

/// `phase/obstacles/<name>`: the closed polyline `outline` and its fill (see
/// [`fill_chords`]), static, labelled `name`, under the tree. The first strip is the outline,
/// the others the chords.
pub fn log_obstacle(rec: &RecordingStream, name: &str, outline: &[Point]) -> Result<(), VizError> {
    let entity = paths::obstacle(name);
    let where_ = entity.to_string();
    if outline.len() < 3 {
        return Err(invalid(&where_, "an outline needs at least three points"));
    }
    let mut strips = vec![all_to_f32(&where_, outline)?];
    for chord in fill_chords(outline, FILL_CHORDS) {
        strips.push(all_to_f32(&where_, &chord)?);
    }
    let n = strips.len();
    let colors = std::iter::once(style::OBSTACLE)
        .chain(std::iter::repeat_n(style::obstacle_fill(), n - 1))
        .collect::<Vec<_>>();
    let radii = std::iter::once(style::outline_radius())
        .chain(std::iter::repeat_n(style::obstacle_fill_radius(), n - 1))
        .collect::<Vec<_>>();
    let lines = LineStrips2D::new(strips)
        .with_colors(colors)
        .with_radii(radii)
        .with_labels([name])
        .with_show_labels(true)
        .with_draw_order(style::OBSTACLE_DRAW_ORDER);
    rec.log_static(entity, &lines)?;
    if let Some(info) = rec.store_info() {
        DRAWN
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .insert(info.store_id);
    }
    Ok(())
}

/// Logs each obstacle of `obstacles` that lives in the plane of `axes` (see
/// [`outline_in_plane`], [`log_obstacle`]); returns the others, for the summary.
pub fn log_obstacles<'o>(
    rec: &RecordingStream,
    obstacles: &'o Obstacles,
    axes: Axes,
) -> Result<Vec<&'o Obstacle>, VizError> {
    let mut elsewhere = Vec::new();
    for o in obstacles.iter() {
        match outline_in_plane(o, axes) {
            Some(outline) => log_obstacle(rec, &o.name, &outline)?,
            None => elsewhere.push(o),
        }
    }
    Ok(elsewhere)
}

/// A Markdown section naming the obstacles `elsewhere` and the plane each lives in (its
/// states by `state_names`); `None` when there are none.
pub fn elsewhere_markdown(elsewhere: &[&Obstacle], state_names: &[&str]) -> Option<String> {
    if elsewhere.is_empty() {
        return None;
    }
    let name = |i: usize| {
        state_names
            .get(i)
            .map_or_else(|| format!("x{i}"), |n| n.to_string())
    };
    let mut md = String::from(
        "## Obstacles outside the phase plane\n\nNot drawn in the phase plane (they live in \
         another plane of the state):\n\n",
    );
    for o in elsewhere {
        let shape = match o.shape {
            ocp::Shape::Box { .. } => "box",
            ocp::Shape::Disc { .. } => "disc",
            ocp::Shape::Polygon { .. } => "polygon",
        };
        md.push_str(&format!(
            "- `{}`: {shape} in the plane ({}, {})\n",
            o.name,
            name(o.axes[0]),
            name(o.axes[1])
        ));
    }
    Some(md)
}

/// `phase/checked/<planner>`: for each `(iteration, points)` of `paths` (in order), the
/// checked states of the best path logged at that iteration, as one row of one chunk; the
/// style is logged once, static. Nothing when no path has a checked state.
pub fn log_checked_states(
    rec: &RecordingStream,
    planner: &str,
    paths: &[(u64, &Strip)],
) -> Result<(), VizError> {
    if paths.iter().all(|(_, p)| p.is_empty()) {
        return Ok(());
    }
    let entity = paths::checked(planner);
    let style = Points2D::update_fields()
        .with_colors([style::color_for(planner)])
        .with_radii([style::checked_radius()])
        .with_draw_order(style::CHECKED_DRAW_ORDER);
    rec.log_static(entity.clone(), &style)?;
    let times = TimeColumn::new_sequence(
        paths::TREE_ITERATION,
        paths.iter().map(|(i, _)| saturating_i64(*i)),
    );
    let points = Points2D::new(paths.iter().flat_map(|(_, p)| p.iter().copied()))
        .columns(paths.iter().map(|(_, p)| p.len()))?;
    Ok(rec.send_columns(entity, [times], points)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chords_span_a_box_and_a_triangle() {
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0], [0.0, 0.0]];
        let c = fill_chords(&square, 4);
        assert_eq!(c.len(), 4);
        for (k, [a, b]) in c.iter().enumerate() {
            let y = (k as f64 + 0.5) / 4.0;
            assert_eq!((*a, *b), ([0.0, y], [2.0, y]));
        }
        // Right triangle (0,0) (2,0) (0,2): the chord at height y spans [0, 2 - y].
        let c = fill_chords(&[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]], 2);
        assert_eq!(c, vec![[[0.0, 0.5], [1.5, 0.5]], [[0.0, 1.5], [0.5, 1.5]]]);
        assert!(fill_chords(&[[0.0, 1.0], [3.0, 1.0], [5.0, 1.0]], 3).is_empty());
    }
}
