//! The growing tree and the best path, on the `tree_iteration` timeline.
//!
//! Edges are logged in batches, each batch once, to its own entity
//! `phase/tree/<planner>/<batch>` at the iteration it was flushed. Under the viewer's
//! latest-at query every batch logged at or before the time cursor is shown and none after
//! it, so the tree at iteration i is exactly the edges flushed by i, and the data written is
//! linear in the number of edges (no cumulative re-logging).
//!
//! A batch is a few line strips along the tree's branches ([`BranchStrips`]): an edge whose
//! parent is the child of an earlier edge of the batch continues that edge's strip, so a
//! branch of k edges costs k + 1 points instead of 2 k. One colour, radius and draw order per
//! batch (the tree is faded and drawn behind everything else); the best path is drawn on top.

use rerun::log::TimeColumn;
use rerun::{LineStrips2D, Points2D, RecordingStream};

use crate::error::VizError;
use crate::geometry::{Point, all_to_f32};
use crate::timeline::{at_tree_iteration, saturating_i64, send_at};
use crate::{paths, style};

/// A tree edge, parent then child, in viewer coordinates.
pub type Edge = [[f32; 2]; 2];

/// A line strip in viewer coordinates.
pub type Strip = Vec<[f32; 2]>;

/// `phase/tree/<planner>/<batch>`: `edges` as one row at `iteration`, one 2-point strip each.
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
    let strips: Vec<Strip> = edges.iter().map(|e| e.to_vec()).collect();
    log_tree_strips(rec, planner, batch, iteration, &strips)
}

/// `phase/tree/<planner>/<batch>`: `strips` (e.g. from [`BranchStrips::take_strips`]) as
/// one row at `iteration`, faded and behind the rest of the plane (see [`log_tree_edges`]).
pub fn log_tree_strips(
    rec: &RecordingStream,
    planner: &str,
    batch: usize,
    iteration: u64,
    strips: &[Strip],
) -> Result<(), VizError> {
    send_at(
        rec,
        paths::tree_batch(planner, batch),
        at_tree_iteration(iteration),
        &tree_lines(planner, strips),
    )
}

/// `strips` of `planner`'s tree as they are drawn: its colour faded, thin, behind the rest.
fn tree_lines(planner: &str, strips: &[Strip]) -> LineStrips2D {
    let color = style::with_alpha(style::color_for(planner), style::TREE_ALPHA);
    LineStrips2D::new(strips.iter().cloned())
        .with_colors([color])
        .with_radii([style::tree_radius()])
        .with_draw_order(style::TREE_DRAW_ORDER)
}

/// At `iteration`: a recursive `Clear` of `phase/tree/<planner>` (every edge batch), then
/// `strips`, the planner's final tree, as the one entity `phase/final_tree/<planner>` in the
/// tree's style. For a planner that removes nodes (SST): the viewer shows every node added
/// before `iteration` and the tree the planner kept from then on.
pub fn log_final_tree(
    rec: &RecordingStream,
    planner: &str,
    iteration: u64,
    strips: &[Strip],
) -> Result<(), VizError> {
    send_at(
        rec,
        paths::tree(planner),
        at_tree_iteration(iteration),
        &rerun::Clear::recursive(),
    )?;
    send_at(
        rec,
        paths::final_tree(planner),
        at_tree_iteration(iteration),
        &tree_lines(planner, strips),
    )
}

/// `phase/best/<planner>`: the best path found so far, logged at `iteration` (the viewer then
/// shows the latest improvement at or before the cursor), on top of the tree.
pub fn log_best_path(
    rec: &RecordingStream,
    planner: &str,
    iteration: u64,
    points: &[Point],
) -> Result<(), VizError> {
    let entity = paths::best(planner);
    let strip = all_to_f32(&entity.to_string(), points)?;
    log_best_paths(rec, planner, &[(iteration, &strip)])
}

/// `phase/polished/<planner>`: the polished best path of a planner that polishes its result,
/// from `iteration` (the planner's last) on, in its polished colour (see
/// [`style::polished_color`]), above the raw best path. It carries no label: it lies on the
/// optimum it was polished to, whose label is already there (the entity path names it).
pub fn log_polished_path(
    rec: &RecordingStream,
    planner: &str,
    iteration: u64,
    points: &[Point],
) -> Result<(), VizError> {
    let entity = paths::polished(planner);
    let strip = all_to_f32(&entity.to_string(), points)?;
    let lines = LineStrips2D::new([strip])
        .with_colors([style::polished_color(planner)])
        .with_radii([style::path_radius()])
        .with_draw_order(style::POLISHED_PATH_DRAW_ORDER);
    send_at(rec, entity, at_tree_iteration(iteration), &lines)
}

/// `phase/best/<planner>`: each `(iteration, path)` of `improvements` (in order) as one row
/// of one chunk, with the style of [`log_best_path`] logged once, static.
pub fn log_best_paths(
    rec: &RecordingStream,
    planner: &str,
    improvements: &[(u64, &Strip)],
) -> Result<(), VizError> {
    let entity = paths::best(planner);
    if improvements.is_empty() {
        return Ok(());
    }
    let color = style::color_for(planner);
    let style = LineStrips2D::update_fields()
        .with_colors([color])
        .with_radii([style::path_radius()])
        .with_draw_order(style::BEST_PATH_DRAW_ORDER);
    rec.log_static(entity.clone(), &style)?;
    // The label on a point of each path (see `crate::labels`), moving with the path.
    let tag = Points2D::update_fields()
        .with_colors([color])
        .with_radii([style::start_radius()])
        .with_labels([planner]);
    rec.log_static(entity.clone(), &tag)?;
    let fraction = crate::labels::fraction(rec, planner);
    let times = || {
        TimeColumn::new_sequence(
            paths::TREE_ITERATION,
            improvements.iter().map(|(i, _)| saturating_i64(*i)),
        )
    };
    let anchors = improvements
        .iter()
        .map(|(_, p)| crate::labels::anchor(p, fraction).unwrap_or_default());
    let points = Points2D::new(anchors).columns_of_unit_batches()?;
    rec.send_columns(entity.clone(), [times()], points)?;
    let strips = LineStrips2D::new(improvements.iter().map(|(_, p)| (*p).clone()))
        .columns_of_unit_batches()?;
    Ok(rec.send_columns(entity, [times()], strips)?)
}

/// Sentinel of [`BranchStrips`]: no edge.
const NONE: u32 = u32::MAX;

/// One edge of a batch: tree indices and viewer coordinates of parent and child.
#[derive(Debug, Clone, Copy)]
struct BatchEdge {
    parent: u32,
    child: u32,
    from: [f32; 2],
    to: [f32; 2],
}

/// The edges of one batch, turned into line strips along the tree's branches.
///
/// [`Self::push`] records an edge; [`Self::take_strips`] returns the strips and empties the
/// batch. Each edge is in exactly one strip as one segment: an edge continues the strip of
/// the batch's edge into its parent when that edge has not been continued yet and ends where
/// this one starts (an edge drawn across an angle's wrap does not); otherwise it starts a
/// strip at its parent. The buffers are kept between batches.
#[derive(Debug, Default)]
pub struct BranchStrips {
    edges: Vec<BatchEdge>,
    /// Scratch: (child index, position in `edges`), sorted.
    by_child: Vec<(u32, u32)>,
    /// Scratch: the edge continuing each edge's strip, or [`NONE`].
    next: Vec<u32>,
    /// Scratch: whether each edge starts a strip.
    starts: Vec<bool>,
}

impl BranchStrips {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the edge `parent -> child` (tree indices), drawn from `from` to `to`.
    pub fn push(&mut self, parent: usize, child: usize, from: [f32; 2], to: [f32; 2]) {
        let index = |i: usize| u32::try_from(i).unwrap_or(NONE - 1);
        self.edges.push(BatchEdge {
            parent: index(parent),
            child: index(child),
            from,
            to,
        });
    }

    /// Edges pushed since the last [`Self::take_strips`].
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether no edge is pending.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// The pending edges as strips along branches (see the type's docs); empties the batch.
    pub fn take_strips(&mut self) -> Vec<Strip> {
        let n = self.edges.len();
        self.by_child.clear();
        self.by_child.extend(
            self.edges
                .iter()
                .enumerate()
                .map(|(k, e)| (e.child, k as u32)),
        );
        self.by_child.sort_unstable();
        self.next.clear();
        self.next.resize(n, NONE);
        self.starts.clear();
        self.starts.resize(n, true);
        for k in 0..n {
            let e = self.edges[k];
            let found = self
                .by_child
                .binary_search_by_key(&e.parent, |&(child, _)| child);
            if let Ok(at) = found {
                let p = self.by_child[at].1 as usize;
                if p < k && self.next[p] == NONE && self.edges[p].to == e.from {
                    self.next[p] = k as u32;
                    self.starts[k] = false;
                }
            }
        }
        let mut strips = Vec::new();
        for k in (0..n).filter(|&k| self.starts[k]) {
            let mut strip = vec![self.edges[k].from, self.edges[k].to];
            let mut at = self.next[k];
            while at != NONE {
                strip.push(self.edges[at as usize].to);
                at = self.next[at as usize];
            }
            strips.push(strip);
        }
        self.edges.clear();
        strips
    }
}

/// The number of segments (edges) drawn by `strips`.
pub fn segment_count(strips: &[Strip]) -> usize {
    strips.iter().map(|s| s.len().saturating_sub(1)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f32) -> [f32; 2] {
        [x, 0.0]
    }

    #[test]
    fn branches_become_strips_and_every_edge_is_drawn_once() {
        // Tree: 0 -> 1 -> 2 -> 3, 1 -> 4, 0 -> 5 (node k at x = k).
        let mut b = BranchStrips::new();
        for (parent, child) in [(0, 1), (1, 2), (2, 3), (1, 4), (0, 5)] {
            b.push(parent, child, p(parent as f32), p(child as f32));
        }
        assert_eq!(b.len(), 5);
        let strips = b.take_strips();
        assert_eq!(
            strips,
            vec![
                vec![p(0.0), p(1.0), p(2.0), p(3.0)],
                vec![p(1.0), p(4.0)],
                vec![p(0.0), p(5.0)],
            ]
        );
        assert_eq!(segment_count(&strips), 5);
        assert!(b.is_empty());
        // The next batch starts afresh: an edge from a node of the last batch starts a strip.
        b.push(3, 6, p(3.0), p(6.0));
        b.push(6, 7, p(6.0), p(7.0));
        assert_eq!(b.take_strips(), vec![vec![p(3.0), p(6.0), p(7.0)]]);
    }

    #[test]
    fn an_edge_that_does_not_start_where_its_parent_ended_starts_a_strip() {
        // Node 1 drawn at 3.2 from 0 (past a wrap), its child from its wrapped image -3.08.
        let mut b = BranchStrips::new();
        b.push(0, 1, p(3.0), p(3.2));
        b.push(1, 2, p(-3.08), p(-3.0));
        let strips = b.take_strips();
        assert_eq!(strips.len(), 2);
        assert_eq!(segment_count(&strips), 2);
    }
}
