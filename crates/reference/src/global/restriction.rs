//! The convex restriction of a face assignment: the best path of its class.

use std::time::Instant;

use ocp::{Problem, System};

use super::faces::FaceAssignment;
use super::program::{FaceRow, ObstacleQp, Pair, Solved};
use crate::error::ReferenceError;
use crate::qp::{Formulation, QpSolution, map_status};
use crate::terminal::Terminal;

/// How far outside its held face a restricted path's checked state is kept (state units):
/// enough for the exact re-simulation of its controls to stay strictly outside the open
/// obstacle despite solver tolerance (1e-9), small enough to move the cost by far less than
/// the 1e-6 relative gap.
pub const FACE_MARGIN: f64 = 1e-8;

/// The best path of `n_steps` steps in the class `faces`: [`crate::solve_qp`]'s QP (same cost,
/// boxes and terminal) with every checked state outside its held face by [`FACE_MARGIN`] (a
/// convex restriction of the obstacle-free space: its optimum is feasible for the obstacle
/// problem, an upper bound on its optimum). "Polish in the planner's homotopy class" when
/// `faces` is [`super::face_assignment`] of a planner's path. The states are the exact
/// re-simulation of the controls. An empty class (infeasible) is a status.
pub fn restricted_optimum<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    faces: &FaceAssignment,
) -> Result<QpSolution<NX, NU>, ReferenceError> {
    let started = Instant::now();
    let qp = ObstacleQp::new(problem, n_steps, terminal)?;
    let (solved, _) = restrict(&qp, faces)?;
    let mut out = qp_solution(&qp, &solved);
    out.wall_time = started.elapsed().as_secs_f64();
    Ok(out)
}

/// The face rows of an assignment (with [`FACE_MARGIN`]).
pub(crate) fn restriction_rows<const NX: usize, const NU: usize>(
    qp: &ObstacleQp<NX, NU>,
    faces: &FaceAssignment,
) -> Result<Vec<FaceRow>, ReferenceError> {
    if qp.obstacles.is_empty() {
        return Ok(Vec::new());
    }
    if !faces.fits(&qp.obstacles, qp.n, qp.m) {
        return Err(ReferenceError::BadProblem(
            "the face assignment does not fit the problem's steps, checks and obstacles",
        ));
    }
    Ok(faces
        .faces
        .iter()
        .enumerate()
        .map(|(p, held)| {
            let pair: Pair = qp.pair(p);
            FaceRow {
                pair,
                face: held
                    .face(&qp.obstacles[pair.obstacle])
                    .expect("checked by fits"),
                margin: FACE_MARGIN,
            }
        })
        .collect())
}

/// Solve the restriction of `faces` on an assembled program; also the number of rows.
pub(crate) fn restrict<const NX: usize, const NU: usize>(
    qp: &ObstacleQp<NX, NU>,
    faces: &FaceAssignment,
) -> Result<(Solved<NU>, usize), ReferenceError> {
    let rows = restriction_rows(qp, faces)?;
    Ok((qp.solve_accurate(&rows)?, rows.len()))
}

/// A solve of the program as a [`QpSolution`] (states re-simulated exactly).
pub(crate) fn qp_solution<const NX: usize, const NU: usize>(
    qp: &ObstacleQp<NX, NU>,
    solved: &Solved<NU>,
) -> QpSolution<NX, NU> {
    let status = map_status(solved.status);
    let mut out = QpSolution {
        status,
        solver_status: format!("{:?}", solved.status),
        formulation: Formulation::Sparse,
        solves: 1,
        n_steps: qp.n,
        dt: qp.data.dt,
        terminal: qp.terminal,
        state_box: true,
        cost: None,
        time_cost: qp.data.time_cost(qp.n),
        controls: Vec::new(),
        states: Vec::new(),
        max_abs_control: 0.0,
        terminal_error: None,
        dynamics_residual: None,
        solve_time: solved.solve_time,
        wall_time: 0.0,
        iterations: solved.iterations,
    };
    if status.is_solved() {
        let states = qp.rollout(&solved.controls);
        out.cost = Some(qp.cost(&solved.controls));
        out.max_abs_control = solved.controls.iter().map(|u| u.amax()).fold(0.0, f64::max);
        out.terminal_error = Some((states[qp.n] - qp.goal).norm());
        out.dynamics_residual = Some(0.0);
        out.controls = solved.controls.clone();
        out.states = states;
    }
    out
}
