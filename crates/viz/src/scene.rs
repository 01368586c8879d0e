//! The static part of the phase plane: state box, goal ball, start, reference trajectories,
//! and a Markdown summary. Static data is visible on every timeline.

use rerun::components::MediaType;
use rerun::{Boxes2D, LineStrips2D, Points2D, RecordingStream, TextDocument, Transform3D};

use crate::error::VizError;
use crate::geometry::{Point, all_to_f32, circle, invalid, to_f32};
use crate::{paths, style};

/// Vertices used to draw the goal ball.
const GOAL_SEGMENTS: usize = 96;

/// The fixed geometry of a problem, projected on the phase plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scene {
    /// Lower corner of the state box.
    pub box_min: Point,
    /// Upper corner of the state box.
    pub box_max: Point,
    /// Centre of the goal ball.
    pub goal: Point,
    /// Radius of the goal ball (`goal_tol`).
    pub goal_radius: f64,
    /// Start state.
    pub start: Point,
}

/// The most elongated state box drawn at its true proportions: width over height (or height
/// over width) beyond this, the phase plane is stretched to a square (see [`frame_scale`]).
pub const MAX_BOX_ASPECT: f64 = 2.0;

/// Logs the state box, goal ball and start (see [`log_state_box`], [`log_goal`],
/// [`log_start`]) and the phase frame that fits the box (see [`frame_scale`]).
pub fn log_scene(rec: &RecordingStream, scene: &Scene) -> Result<(), VizError> {
    log_state_box(rec, scene.box_min, scene.box_max)?;
    log_goal(rec, scene.goal, scene.goal_radius)?;
    log_start(rec, scene.start)?;
    let scale = frame_scale(scene.box_min, scene.box_max);
    Ok(rec.log_static(paths::PHASE, &Transform3D::from_scale(scale))?)
}

/// `phase`: a static y-flip, so the phase plane is drawn y-up (Rerun's 2-D views are y-down
/// like images and ignore view coordinates). The logged data keeps its true coordinates.
/// [`log_scene`] replaces it with the frame of the problem's box.
pub fn log_phase_frame(rec: &RecordingStream) -> Result<(), VizError> {
    Ok(rec.log_static(paths::PHASE, &Transform3D::from_scale([1.0, -1.0, 1.0]))?)
}

/// The scale of the `phase` frame for the box `[min, max]`: y flipped, and y stretched so
/// the box is drawn square when its sides differ by more than [`MAX_BOX_ASPECT`].
///
/// A 2-D view draws one unit of x and of y the same length and its visual bounds cannot
/// change that, so a pendulum's box of 2 pi by 16 would be a thin strip; the data keep
/// their true coordinates, the goal ball is then drawn as an ellipse.
pub fn frame_scale(min: Point, max: Point) -> [f32; 3] {
    let (w, h) = (max[0] - min[0], max[1] - min[1]);
    let aspect = w / h;
    let stretch = if aspect.is_finite()
        && aspect > 0.0
        && !(1.0 / MAX_BOX_ASPECT..=MAX_BOX_ASPECT).contains(&aspect)
    {
        aspect
    } else {
        1.0
    };
    [1.0, -(stretch as f32), 1.0]
}

/// `phase/state_box`: the rectangle `[min, max]`, static.
pub fn log_state_box(rec: &RecordingStream, min: Point, max: Point) -> Result<(), VizError> {
    let lo = to_f32(paths::STATE_BOX, min)?;
    let hi = to_f32(paths::STATE_BOX, max)?;
    if !(lo[0] < hi[0] && lo[1] < hi[1]) {
        return Err(invalid(
            paths::STATE_BOX,
            format!("min {min:?} is not below max {max:?}"),
        ));
    }
    let boxes = Boxes2D::from_mins_and_sizes([lo], [[hi[0] - lo[0], hi[1] - lo[1]]])
        .with_colors([style::OUTLINE])
        .with_radii([style::outline_radius()])
        .with_labels(["state box"]);
    Ok(rec.log_static(paths::STATE_BOX, &boxes)?)
}

/// `phase/goal`: the goal ball as a closed line strip of radius `radius`, static.
pub fn log_goal(rec: &RecordingStream, center: Point, radius: f64) -> Result<(), VizError> {
    let c = to_f32(paths::GOAL, center)?;
    if !(radius.is_finite() && radius > 0.0) {
        return Err(invalid(
            paths::GOAL,
            format!("radius {radius} is not positive"),
        ));
    }
    let strip = circle(c, radius as f32, GOAL_SEGMENTS);
    let lines = LineStrips2D::new([strip])
        .with_colors([style::GOAL])
        .with_radii([style::outline_radius()])
        .with_labels(["goal"]);
    Ok(rec.log_static(paths::GOAL, &lines)?)
}

/// `phase/start`: the start state as a point, static.
pub fn log_start(rec: &RecordingStream, start: Point) -> Result<(), VizError> {
    let p = to_f32(paths::START, start)?;
    let points = Points2D::new([p])
        .with_colors([style::START])
        .with_radii([style::start_radius()])
        .with_labels(["start"]);
    Ok(rec.log_static(paths::START, &points)?)
}

/// `phase/reference/<solver>`: a reference solver's optimal trajectory, static.
pub fn log_reference_trajectory(
    rec: &RecordingStream,
    solver: &str,
    points: &[Point],
) -> Result<(), VizError> {
    let entity = paths::reference(solver);
    let strip = all_to_f32(&entity.to_string(), points)?;
    let color = style::color_for(solver);
    let fraction = crate::labels::fraction(rec, solver);
    let tag = crate::labels::anchor(&strip, fraction).map(|at| {
        Points2D::new([at])
            .with_colors([color])
            .with_radii([style::start_radius()])
            .with_labels([solver])
    });
    let lines = LineStrips2D::new([strip])
        .with_colors([color])
        .with_radii([style::path_radius()]);
    rec.log_static(entity.clone(), &lines)?;
    if let Some(tag) = tag {
        rec.log_static(entity, &tag)?;
    }
    Ok(())
}

/// `summary`: a Markdown document (problem, costs, gaps), static.
pub fn log_summary(rec: &RecordingStream, markdown: &str) -> Result<(), VizError> {
    let doc = TextDocument::new(markdown).with_media_type(MediaType::markdown());
    Ok(rec.log_static(paths::SUMMARY, &doc)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elongated_boxes_are_drawn_square_and_others_true_to_scale() {
        assert_eq!(frame_scale([-2.0, -2.0], [2.0, 2.0]), [1.0, -1.0, 1.0]);
        assert_eq!(frame_scale([0.0, 0.0], [2.0, 1.0]), [1.0, -1.0, 1.0]);
        // The pendulum: theta in [-pi, pi] (wrapped), omega in [-8, 8].
        let pi = std::f64::consts::PI;
        let [sx, sy, _] = frame_scale([-pi, -8.0], [pi, 8.0]);
        let drawn = (2.0 * pi) / (16.0 * f64::from(-sy) / f64::from(sx));
        assert!((drawn - 1.0).abs() < 1e-6, "drawn aspect {drawn}");
        // Wide boxes are stretched up the same way.
        let [_, sy, _] = frame_scale([0.0, 0.0], [10.0, 1.0]);
        assert!((sy + 10.0).abs() < 1e-6);
    }
}
