//! The static scene of an [`ocp::Problem`], projected on two state coordinates.

use ocp::{Problem, System};

use crate::observer::Axes;
use crate::scene::Scene;

/// State box, goal ball (`goal_tol`) and start of `problem` on `axes`.
///
/// The goal ball of an NX-dimensional problem is drawn as the circle of radius `goal_tol`
/// in the plane of `axes` (its section through the goal).
pub fn scene_of<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    axes: Axes,
) -> Scene {
    Scene {
        box_min: axes.project_f64(&problem.state_box.min),
        box_max: axes.project_f64(&problem.state_box.max),
        goal: axes.project_f64(&problem.goal),
        goal_radius: problem.goal_tol,
        start: axes.project_f64(&problem.x0),
    }
}
