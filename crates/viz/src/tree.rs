//! The growing tree and the best path, on the `iteration` timeline.
//!
//! Edges are logged in batches, each batch once, to its own entity
//! `phase/tree/<planner>/<batch>` at the iteration it was flushed. Under the viewer's
//! latest-at query every batch logged at or before the time cursor is shown and none after
//! it, so the tree at iteration i is exactly the edges flushed by i, and the data written is
//! linear in the number of edges (no cumulative re-logging).

use rerun::{LineStrips2D, RecordingStream};

use crate::error::VizError;
use crate::geometry::{Point, all_to_f32};
use crate::timeline::{at_iteration, send_at};
use crate::{paths, style};

/// A tree edge, parent then child, in viewer coordinates.
pub type Edge = [[f32; 2]; 2];

/// `phase/tree/<planner>/<batch>`: `edges` as one row at `iteration`.
///
/// Each `batch` index must be used once per planner: a second call with the same index
/// replaces the first batch from its iteration on.
pub fn log_tree_edges(
    rec: &RecordingStream,
    planner: &str,
    batch: usize,
    iteration: u64,
    edges: &[Edge],
) -> Result<(), VizError> {
    let color = style::with_alpha(style::color_for(planner), style::TREE_ALPHA);
    let lines = LineStrips2D::new(edges.iter().copied())
        .with_colors([color])
        .with_radii([style::tree_radius()]);
    send_at(
        rec,
        paths::tree_batch(planner, batch),
        at_iteration(iteration),
        &lines,
    )
}

/// `phase/best/<planner>`: the best path found so far, logged at `iteration` (the viewer then
/// shows the latest improvement at or before the cursor).
pub fn log_best_path(
    rec: &RecordingStream,
    planner: &str,
    iteration: u64,
    points: &[Point],
) -> Result<(), VizError> {
    let entity = paths::best(planner);
    let strip = all_to_f32(&entity.to_string(), points)?;
    log_best_path_f32(rec, planner, iteration, strip)
}

pub(crate) fn log_best_path_f32(
    rec: &RecordingStream,
    planner: &str,
    iteration: u64,
    strip: Vec<[f32; 2]>,
) -> Result<(), VizError> {
    let lines = LineStrips2D::new([strip])
        .with_colors([style::color_for(planner)])
        .with_radii([style::path_radius()])
        .with_labels([planner]);
    send_at(rec, paths::best(planner), at_iteration(iteration), &lines)
}
