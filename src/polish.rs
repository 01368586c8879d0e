//! `polish`: the hybrid step after a planner. Keep the best path's horizon N and solve the
//! local optimal-control problem from it — the QP of the reference crate for a linear system
//! (its optimum at N is global, so the path only fixes N), sequential convex programming
//! warm-started from the path's controls otherwise. The polished controls are re-simulated
//! with the problem's own propagator, and they replace the raw path only if that re-simulated
//! path is feasible (inside the state and control boxes, ending in the goal ball) and cheaper.
//! So the polished cost never exceeds the raw cost.
//!
//! Among obstacles a linear system's path is polished in its own homotopy class: the convex
//! restriction that keeps, at every checked instant, the face of each obstacle the path is
//! outside of (`reference::restricted_optimum`), and the re-simulated path must also pass the
//! collision check. A nonlinear path among obstacles is polished by SCP, which does not impose
//! the obstacles: a polished path that collides is rejected, so the raw path stays.

use nalgebra::SVector;
use ocp::{Problem, System};
use planners::Solution;

use crate::compare::ReferenceKind;
use reference::{QpOptions, Terminal};
use serde::Serialize;

/// Relative slack on the goal ball and the boxes when checking a re-simulated polished path:
/// the solvers meet their constraints to about 1e-8.
pub const FEASIBILITY_SLACK: f64 = 1e-7;

/// What polishing one path gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Polished {
    /// `qp` or `scp`.
    pub solver: ReferenceKind,
    /// The solver's status name.
    pub status: String,
    /// The cost after polishing: the re-simulated polished cost when it was accepted, else
    /// the raw cost.
    pub cost: f64,
    /// The raw cost it started from.
    pub raw_cost: f64,
    /// Whether the polished path replaced the raw one.
    pub accepted: bool,
    /// Why it was not accepted, when it was not.
    pub rejected_because: Option<String>,
    /// The polished controls (the raw ones when not accepted).
    #[serde(skip)]
    pub controls: Vec<Vec<f64>>,
}

/// Polish `path` (found from `problem.x0`) at its own horizon.
pub fn polish<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    path: &Solution<NX, NU>,
) -> Polished {
    let terminal = Terminal::goal_ball(problem.goal_tol);
    let linear = problem.system.linear_form().is_some();
    let (solver, status, controls) = if linear && !problem.obstacles.is_empty() {
        in_class(problem, path, terminal)
    } else if linear {
        match reference::solve_qp(problem, path.steps, terminal, QpOptions { state_box: true }) {
            Ok(qp) if qp.status.is_solved() => {
                (ReferenceKind::Qp, qp.status.name().to_string(), qp.controls)
            }
            Ok(qp) => (ReferenceKind::Qp, qp.status.name().to_string(), Vec::new()),
            Err(e) => (ReferenceKind::Qp, format!("error: {e}"), Vec::new()),
        }
    } else {
        scp(problem, path, terminal)
    };
    let raw = |why: String| Polished {
        solver,
        status: status.clone(),
        cost: path.cost,
        raw_cost: path.cost,
        accepted: false,
        rejected_because: Some(why),
        controls: to_rows(&path.controls),
    };
    if controls.len() != path.steps {
        return raw(format!("the {solver} did not solve ({status})"));
    }
    match check_feasible(problem, &controls) {
        Err(why) => raw(why),
        Ok(cost) if cost > path.cost => raw(format!(
            "the polished path costs more ({cost:.9} > {:.9})",
            path.cost
        )),
        Ok(cost) => Polished {
            solver,
            status,
            cost,
            raw_cost: path.cost,
            accepted: true,
            rejected_because: None,
            controls: to_rows(&controls),
        },
    }
}

/// Among obstacles (linear system): the convex restriction to the faces the path is outside
/// of at each checked instant, the best path in the planner's homotopy class.
fn in_class<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    path: &Solution<NX, NU>,
    terminal: Terminal,
) -> (ReferenceKind, String, Vec<SVector<f64, NU>>) {
    let solved = reference::face_assignment(problem, &path.states, &path.controls)
        .and_then(|faces| reference::restricted_optimum(problem, path.steps, terminal, &faces));
    match solved {
        Ok(qp) if qp.status.is_solved() => {
            (ReferenceKind::Qp, qp.status.name().to_string(), qp.controls)
        }
        Ok(qp) => (ReferenceKind::Qp, qp.status.name().to_string(), Vec::new()),
        Err(e) => (ReferenceKind::Qp, format!("error: {e}"), Vec::new()),
    }
}

fn to_rows<const NU: usize>(controls: &[SVector<f64, NU>]) -> Vec<Vec<f64>> {
    controls
        .iter()
        .map(|u| u.iter().copied().collect())
        .collect()
}

/// SCP from the path's controls.
fn scp<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    path: &Solution<NX, NU>,
    terminal: Terminal,
) -> (ReferenceKind, String, Vec<SVector<f64, NU>>) {
    let warm = reference::WarmStart::Controls(path.controls.clone());
    match reference::solve_scp(
        problem,
        path.steps,
        terminal,
        &warm,
        &reference::ScpOptions::default(),
    ) {
        Ok(s) if s.status.is_solved() && s.feasible => {
            (ReferenceKind::Scp, s.status.name().to_string(), s.controls)
        }
        Ok(s) => (ReferenceKind::Scp, s.status.name().to_string(), Vec::new()),
        Err(e) => (ReferenceKind::Scp, format!("error: {e}"), Vec::new()),
    }
}

/// Re-simulate `controls` from `problem.x0`; the cost if the path is feasible.
pub fn check_feasible<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    controls: &[SVector<f64, NU>],
) -> Result<f64, String> {
    let slack = |lo: f64, hi: f64| FEASIBILITY_SLACK * (hi - lo).abs().max(1.0);
    for (k, u) in controls.iter().enumerate() {
        for i in 0..NU {
            let (lo, hi) = (problem.control_box.min[i], problem.control_box.max[i]);
            if u[i] < lo - slack(lo, hi) || u[i] > hi + slack(lo, hi) {
                return Err(format!("u_{k}[{i}] = {} is outside [{lo}, {hi}]", u[i]));
            }
        }
    }
    let propagator = problem
        .propagator()
        .map_err(|e| format!("no propagator: {e}"))?;
    let path = propagator
        .rollout(&problem.x0, controls)
        .map_err(|e| format!("re-simulation failed: {e}"))?;
    for (k, (x, _)) in path.iter().enumerate() {
        for i in 0..NX {
            let (lo, hi) = (problem.state_box.min[i], problem.state_box.max[i]);
            if x[i] < lo - slack(lo, hi) || x[i] > hi + slack(lo, hi) {
                return Err(format!("x_{k}[{i}] = {} leaves [{lo}, {hi}]", x[i]));
            }
        }
    }
    if !problem.obstacles.is_empty() {
        let checker = problem.collision_checker(&propagator);
        for (k, u) in controls.iter().enumerate() {
            if checker.step_collides(&path[k].0, u, &path[k + 1].0) {
                return Err(format!(
                    "step {k} of the re-simulated path collides at a checked instant"
                ));
            }
        }
    }
    let (x_end, cost) = path[path.len() - 1];
    let miss = (x_end - problem.goal).norm();
    if miss > problem.goal_tol * (1.0 + FEASIBILITY_SLACK) {
        return Err(format!(
            "the re-simulated path ends {miss:.9} from the goal (goal_tol {})",
            problem.goal_tol
        ));
    }
    Ok(cost)
}
