//! SCP among obstacles, for any system: the best path near a planner's path in its class —
//! a **best known** cost, never a bound (the nonlinear counterpart of
//! [`crate::restricted_optimum`]).
//!
//! The class is fixed from the warm start, as polish does for a linear system: at every
//! checked instant t_k + j dt / m of every step and for every obstacle, the face of the
//! obstacle that the warm start's checked state is most outside of (a disc: its tangent at
//! the point nearest to that state). [`crate::solve_scp`] then runs with those half-planes as
//! soft rows ([`crate::scp`]'s exact penalty) at the same instants: the knots are SCP's own
//! variables, and the states between the knots — not linear in (x_k, u_k) for a nonlinear
//! system — are the collision checker's own chain of m - 1 sub-steps of dt / m of the file's
//! integrator, linearised by differentiating that chain (variational RK4, exact for the `rk4`
//! sub-step map). Linearising the sub-step map, rather than constraining the knots and
//! re-checking, keeps the rows at exactly the instants the planners are checked at, so the
//! result is feasible for the very problem the planners solve.
//!
//! Pairs whose warm-start state is far outside its held face (farther than
//! [`ObstacleScpOptions::reach`] of the plane's extent in the state box) are left out of the
//! subproblems; the result of each round is checked at every checked instant against the
//! true shapes, and any pair it collides at is added (its face from the warm start's class)
//! for another round from that result, up to [`ObstacleScpOptions::max_rounds`].
//!
//! A result is **best known** when the last round's SCP returned a feasible iterate (goal
//! ball, state box and every row to `feasibility_tol`, with every row's clearance
//! [`ObstacleScpOptions::margin`] above it), its controls re-simulated with the file's
//! integrator reproduce its states, and it is collision-free at every checked instant (true
//! shapes, discs included). Its deepest penetration at
//! [`ocp::obstacles::DENSE_RECHECK_FACTOR`] times the checked instants is reported, as for
//! every path: corner cutting between checked instants is shown, not hidden.

use std::time::Instant;

use nalgebra::SVector;
use ocp::obstacles::{DENSE_RECHECK_FACTOR, Face, Obstacle};
use ocp::{CollisionChecker, IntegratorKind, Problem, System};
use serde::{Deserialize, Serialize};

use crate::error::ReferenceError;
use crate::global::faces::{FaceAssignment, most_outside};
use crate::scp::{
    BetweenJacobians, FaceConstraint, FaceRows, ScpOptions, ScpSolution, WarmStart,
    solve_scp_with_faces,
};
use crate::terminal::Terminal;

/// Options of [`solve_scp_among_obstacles`] beyond [`ScpOptions`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObstacleScpOptions {
    /// A pair enters the first round only when its warm-start state is outside its held face
    /// by at most this fraction of the diagonal of the obstacle's plane in the state box.
    pub reach: f64,
    /// Clearance every row demands beyond its face (state units): larger than SCP's
    /// `feasibility_tol`, so a feasible result is strictly outside the open obstacle.
    pub margin: f64,
    /// Most SCP runs (rounds of added pairs).
    pub max_rounds: usize,
}

impl Default for ObstacleScpOptions {
    /// Reach 0.1, margin 1e-5, 4 rounds.
    fn default() -> Self {
        Self {
            reach: 0.1,
            margin: 1e-5,
            max_rounds: 4,
        }
    }
}

/// The result of [`solve_scp_among_obstacles`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleScpSolution<const NX: usize, const NU: usize> {
    /// Whether the result is a usable best known path (see [`crate::scp_obstacles`]).
    pub best_known: bool,
    /// Its cost (re-simulated), when `best_known`.
    pub cost: Option<f64>,
    /// The last round's SCP run (controls, states, status, iterations).
    pub scp: ScpSolution<NX, NU>,
    /// The class held: the warm start's most-outside faces.
    pub faces: FaceAssignment,
    /// Face rows imposed in the last round.
    pub rows: usize,
    /// SCP runs.
    pub rounds: usize,
    /// Whether the returned path is collision-free at every checked instant (true shapes).
    pub collision_free: bool,
    /// Whether its controls re-simulate to its states (max difference <= 1e-9 (1 + |x|)).
    pub consistent: bool,
    /// Deepest penetration at `DENSE_RECHECK_FACTOR` times the checked instants.
    pub dense_penetration: f64,
    /// The warm start's cost (re-simulated).
    pub warm_start_cost: f64,
    /// SCP iterations over all rounds.
    pub iterations: usize,
    /// Wall-clock seconds.
    pub solve_time: f64,
}

/// The checked states x(t_k + j dt / m), j = 1..m, of every step of `controls` from
/// `problem.x0` under `checker` (the knots from `states`), in time order; `None` when an
/// integration fails.
fn checked_states<const NX: usize, const NU: usize, S: System<NX, NU>>(
    checker: &CollisionChecker<NX, NU, S>,
    states: &[SVector<f64, NX>],
    controls: &[SVector<f64, NU>],
) -> Option<Vec<SVector<f64, NX>>> {
    let mut out = Vec::with_capacity(controls.len() * checker.checks_per_step() as usize);
    for (k, u) in controls.iter().enumerate() {
        let mut failed = false;
        checker.for_each_between(&states[k], u, |x| match x {
            Some(x) => {
                out.push(*x);
                true
            }
            None => {
                failed = true;
                false
            }
        });
        if failed {
            return None;
        }
        out.push(states[k + 1]);
    }
    Some(out)
}

/// The most-outside face of `obstacle` for point `p`.
fn held_face(obstacle: &Obstacle, faces: &[Face], p: [f64; 2]) -> Face {
    most_outside(obstacle, faces, p)
        .face(obstacle)
        .expect("most_outside fits its obstacle")
}

/// A locally optimal path of `n_steps` steps near `warm_start` (a planner's controls, N of
/// them, from `problem.x0`) in its class among the obstacles, by SCP with the class's faces
/// imposed at every checked instant (see [`crate::scp_obstacles`]). Any system; for a linear
/// one with the `exact` integrator it reaches [`crate::restricted_optimum`] of the same class.
pub fn solve_scp_among_obstacles<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    warm_start: &[SVector<f64, NU>],
    options: &ScpOptions,
    obstacle_options: &ObstacleScpOptions,
) -> Result<ObstacleScpSolution<NX, NU>, ReferenceError> {
    let started = Instant::now();
    if warm_start.len() != n_steps {
        return Err(ReferenceError::BadProblem(
            "warm-start controls must have n_steps entries",
        ));
    }
    let o = obstacle_options;
    if o.reach.is_nan() || o.reach < 0.0 {
        return Err(ReferenceError::BadProblem("reach must be >= 0"));
    }
    if !(o.margin.is_finite() && o.margin >= 0.0) || o.max_rounds == 0 {
        return Err(ReferenceError::BadProblem(
            "margin must be finite and >= 0, max_rounds >= 1",
        ));
    }
    let obstacles = problem.obstacles.as_slice();
    for ob in obstacles {
        if ob.axes[0] >= NX || ob.axes[1] >= NX {
            return Err(ReferenceError::BadProblem(
                "obstacle axes must be state coordinates",
            ));
        }
    }
    let propagator = problem
        .propagator()
        .map_err(|e| ReferenceError::NotLinear(e.0))?;
    let checker = CollisionChecker::new(problem, &propagator);
    let m = problem.obstacles.checks_per_step().max(1) as usize;
    let clipped: Vec<SVector<f64, NU>> = warm_start
        .iter()
        .map(|u| {
            let b = &problem.control_box;
            SVector::from_fn(|i, _| u[i].clamp(b.min[i], b.max[i]))
        })
        .collect();
    let warm_roll = propagator
        .rollout(&problem.x0, &clipped)
        .map_err(|_| ReferenceError::BadProblem("the warm start does not re-simulate"))?;
    let warm_start_cost = warm_roll[n_steps].1;
    let warm_states: Vec<SVector<f64, NX>> = warm_roll.into_iter().map(|(x, _)| x).collect();
    let points = checked_states(&checker, &warm_states, &clipped).ok_or(
        ReferenceError::BadProblem("the warm start's checked states do not re-simulate"),
    )?;
    let faces: Vec<Vec<Face>> = obstacles.iter().map(Obstacle::faces).collect();
    let assignment = FaceAssignment {
        n_steps,
        checks_per_step: m,
        n_obstacles: obstacles.len(),
        faces: points
            .iter()
            .flat_map(|x| {
                obstacles
                    .iter()
                    .zip(&faces)
                    .map(move |(ob, f)| most_outside(ob, f, ob.project(x)))
            })
            .collect(),
    };
    // The plane's extent: the diagonal of the state box in the obstacle's axes.
    let extent = |ob: &Obstacle| {
        let (lo, hi) = (problem.state_box.min, problem.state_box.max);
        let d0 = hi[ob.axes[0]] - lo[ob.axes[0]];
        let d1 = hi[ob.axes[1]] - lo[ob.axes[1]];
        let d = d0.hypot(d1);
        if d.is_finite() { d } else { f64::INFINITY }
    };
    let row_of = |instant: usize, oi: usize| {
        let ob = &obstacles[oi];
        FaceConstraint {
            k: instant / m,
            j: instant % m + 1,
            axes: ob.axes,
            face: held_face(ob, &faces[oi], ob.project(&points[instant])),
            margin: o.margin,
        }
    };
    let mut in_rows = vec![false; points.len() * obstacles.len()];
    let mut rows = Vec::new();
    for (instant, x) in points.iter().enumerate() {
        for (oi, ob) in obstacles.iter().enumerate() {
            let row = row_of(instant, oi);
            if row.face.outside_by(ob.project(x)) <= o.reach * extent(ob) {
                in_rows[instant * obstacles.len() + oi] = true;
                rows.push(row);
            }
        }
    }
    let jacobians = match (problem.integrator, problem.system.linear_form()) {
        (IntegratorKind::Exact, Some(lin)) => BetweenJacobians::Exact(
            (1..m)
                .map(|j| {
                    let zoh = ocp::integrator::ZeroOrderHold::new(
                        &lin.a,
                        &lin.b,
                        problem.dt * j as f64 / m as f64,
                    );
                    (zoh.ad, zoh.bd)
                })
                .collect(),
        ),
        (kind, _) => BetweenJacobians::Chained {
            sub_dt: problem.dt / m as f64,
            substeps: match kind {
                IntegratorKind::Rk4 { steps } => steps.div_ceil(m as u32).max(1),
                _ => options.dopri5_substeps.div_ceil(m as u32).max(1),
            },
            source: options.jacobians,
        },
    };
    let mut warm = clipped;
    let mut rounds = 0;
    let mut iterations = 0;
    let (scp, collision_free) = loop {
        rounds += 1;
        let face_rows = FaceRows {
            m,
            checker: checker.clone(),
            jacobians: match &jacobians {
                BetweenJacobians::Exact(v) => BetweenJacobians::Exact(v.clone()),
                BetweenJacobians::Chained {
                    sub_dt,
                    substeps,
                    source,
                } => BetweenJacobians::Chained {
                    sub_dt: *sub_dt,
                    substeps: *substeps,
                    source: *source,
                },
            },
            rows: rows.clone(),
        };
        let scp = solve_scp_with_faces(
            problem,
            n_steps,
            terminal,
            &WarmStart::Controls(warm.clone()),
            options,
            Some(&face_rows),
        )?;
        iterations += scp.iterations;
        let Some(result_points) = checked_states(&checker, &scp.states, &scp.controls) else {
            break (scp, false);
        };
        let mut added = false;
        let mut free = true;
        for (instant, x) in result_points.iter().enumerate() {
            for (oi, ob) in obstacles.iter().enumerate() {
                if ob.contains(x) {
                    free = false;
                    let p = instant * obstacles.len() + oi;
                    if !in_rows[p] {
                        in_rows[p] = true;
                        rows.push(row_of(instant, oi));
                        added = true;
                    }
                }
            }
        }
        if !added || rounds >= o.max_rounds || crate::deadline::expired() {
            break (scp, free);
        }
        warm = scp.controls.clone();
    };
    let consistent = propagator
        .rollout(&problem.x0, &scp.controls)
        .is_ok_and(|roll| {
            roll.iter()
                .zip(&scp.states)
                .all(|((x, _), y)| (x - y).amax() <= 1e-9 * (1.0 + y.amax()))
        });
    let dense = CollisionChecker::with_checks(
        problem,
        &propagator,
        problem.obstacles.checks_per_step() * DENSE_RECHECK_FACTOR,
    );
    let dense_penetration = dense.path_penetration(&scp.states, &scp.controls);
    let best_known = scp.feasible && collision_free && consistent;
    Ok(ObstacleScpSolution {
        best_known,
        cost: best_known.then_some(scp.cost),
        rows: rows.len(),
        scp,
        faces: assignment,
        rounds,
        collision_free,
        consistent,
        dense_penetration,
        warm_start_cost,
        iterations,
        solve_time: started.elapsed().as_secs_f64(),
    })
}
