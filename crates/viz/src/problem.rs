//! The static scene of an [`ocp::Problem`], projected on two state coordinates.

use ocp::{Problem, System};

use crate::observer::Axes;
use crate::scene::Scene;

/// The state box on `axes`: a wrapped angle's side is cut to [-pi, pi] (the box of the raw
/// angle may be wider, e.g. [-2 pi, 2 pi]).
pub fn wrapped_box<const NX: usize>(
    axes: Axes,
    min: &nalgebra::SVector<f64, NX>,
    max: &nalgebra::SVector<f64, NX>,
) -> ([f64; 2], [f64; 2]) {
    use std::f64::consts::PI;
    let side = |k: usize, i: usize| {
        if axes.wrap[k] {
            (min[i].max(-PI), max[i].min(PI))
        } else {
            (min[i], max[i])
        }
    };
    let (x0, x1) = side(0, axes.x);
    let (y0, y1) = side(1, axes.y);
    ([x0, y0], [x1, y1])
}

/// State box, goal ball (`goal_tol`) and start of `problem` on `axes`.
///
/// The goal ball of an NX-dimensional problem is drawn as the circle of radius `goal_tol`
/// in the plane of `axes` (its section through the goal); see [`wrapped_box`] for angles.
pub fn scene_of<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    axes: Axes,
) -> Scene {
    let (box_min, box_max) = wrapped_box(axes, &problem.state_box.min, &problem.state_box.max);
    Scene {
        box_min,
        box_max,
        goal: axes.project_f64(&problem.goal),
        goal_radius: problem.goal_tol,
        start: axes.project_f64(&problem.x0),
    }
}
