//! The local trap: where a local optimiser started from the naive start (the obstacle-free
//! optimum) ends among the obstacles, for a linear system.
//!
//! Start from the relaxation's optimum (the QP that ignores the obstacles). Each round, every
//! run of consecutive checked states that penetrate an obstacle is pushed out through the
//! face of that obstacle nearest to the run (the face it is least inside of, summed over the
//! run; a disc: each state's tangent at its nearest boundary point) — the local choice a
//! gradient or penalty method makes (one face per run: a state-by-state nearest face sends
//! neighbouring states out through different sides, which no path can do; a run next to
//! held states of the same obstacle slides along their face) — and that face is held from
//! then on. When the nearest faces admit no path of N steps, each new run's other faces are
//! tried in order of depth, one run at a time, and the first choice that admits a path is
//! kept (a greedy side choice, never revisited); the convex program with every held face (one Clarabel solve, the crate-private
//! `program::ObstacleQp`) gives the next path. When a round's path
//! is collision-free at every checked instant, the restriction of its own class (the face
//! each checked state is most outside of) polishes it: the local optimum it reached. No face
//! is ever released, so the method cannot cross an obstacle to a cheaper class: that is the
//! trap. It stops after `max_rounds` rounds, or when a round's program is infeasible (the held
//! faces admit no path: stuck), without a result.

use nalgebra::SVector;
use ocp::obstacles::Face;
use ocp::{Problem, System};
use serde::{Deserialize, Serialize};

use super::faces::{FaceAssignment, assignment_of, most_outside};
use super::program::{FaceRow, ObstacleQp};
use super::restriction::{FACE_MARGIN, restrict};
use crate::error::ReferenceError;
use crate::qp::map_status;
use crate::terminal::Terminal;

/// Rounds of [`local_from_relaxation`] by default.
pub const LOCAL_TRAP_ROUNDS: usize = 50;

/// The result of [`local_from_relaxation`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalTrap<const NX: usize, const NU: usize> {
    /// The local optimum's cost (an upper bound on the global optimum: a feasible path),
    /// `None` when the method got stuck or ran out of rounds.
    pub cost: Option<f64>,
    /// Its x_0..x_N (exact zero-order hold; empty without a result).
    pub states: Vec<SVector<f64, NX>>,
    /// Its u_0..u_{N-1}.
    pub controls: Vec<SVector<f64, NU>>,
    /// Its class (empty without a result).
    pub faces: FaceAssignment,
    /// The relaxation's cost (the naive start).
    pub relaxation: Option<f64>,
    /// Rounds of pushing out (convex solves before the final polish).
    pub rounds: usize,
    /// Faces held when the pushing stopped.
    pub held: usize,
    /// Why it ended: `collision_free`, `stuck` (a round infeasible or unsolved), `rounds`
    /// (the limit), `no_relaxation` (the naive start itself infeasible).
    pub outcome: String,
}

/// The local optimum reached from the obstacle-free optimum at `n_steps` (see
/// [`crate::global::local`]), at most `max_rounds` rounds.
pub fn local_from_relaxation<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    n_steps: usize,
    terminal: Terminal,
    max_rounds: usize,
) -> Result<LocalTrap<NX, NU>, ReferenceError> {
    let qp = ObstacleQp::new(problem, n_steps, terminal)?;
    let mut out = LocalTrap {
        cost: None,
        states: Vec::new(),
        controls: Vec::new(),
        faces: FaceAssignment::default(),
        relaxation: None,
        rounds: 0,
        held: 0,
        outcome: "no_relaxation".into(),
    };
    let root = qp.solve_accurate(&[])?;
    if !map_status(root.status).is_solved() {
        return Ok(out);
    }
    out.relaxation = Some(qp.cost(&root.controls));
    let n_obs = qp.obstacles.len();
    let mut held: Vec<Option<Face>> = vec![None; qp.pairs()];
    let mut rows: Vec<FaceRow> = Vec::new();
    let mut controls = root.controls;
    out.outcome = "rounds".into();
    loop {
        let states = qp.rollout(&controls);
        let points = qp.checked_states(&states, &controls);
        let mut collides = false;
        // This round's new runs: (obstacle, instants, candidate faces in order of choice;
        // `None` for a disc: each state's own tangent).
        let mut runs: Vec<(usize, Vec<usize>, Vec<Option<Face>>)> = Vec::new();
        for (o, ob) in qp.obstacles.iter().enumerate() {
            let inside: Vec<bool> = points
                .iter()
                .map(|x| ob.contains_point(ob.project(x)))
                .collect();
            collides |= inside.iter().any(|&c| c);
            // Runs of consecutive penetrating instants not yet held.
            let mut start = 0;
            while start < inside.len() {
                let fresh = |i: usize| inside[i] && held[i * n_obs + o].is_none();
                if !fresh(start) {
                    start += 1;
                    continue;
                }
                let mut end = start;
                while end + 1 < inside.len() && fresh(end + 1) {
                    end += 1;
                }
                let run: Vec<usize> = (start..=end).collect();
                // A box or polygon: the faces by how deep the run as a whole is inside them
                // (summed penetration), the least first; a run next to held instants of the
                // same obstacle slides along their face first.
                let depth = |f: &Face| -> f64 {
                    run.iter()
                        .map(|&i| (-f.outside_by(ob.project(&points[i]))).max(0.0))
                        .sum()
                };
                let mut candidates: Vec<Face> = qp.faces[o].clone();
                candidates.sort_by(|a, b| depth(a).total_cmp(&depth(b)));
                let neighbour = [
                    start.checked_sub(1),
                    (end + 1 < inside.len()).then_some(end + 1),
                ]
                .into_iter()
                .flatten()
                .filter_map(|i| held[i * n_obs + o])
                .min_by(|a, b| depth(a).total_cmp(&depth(b)));
                if let Some(f) = neighbour {
                    candidates.retain(|c| *c != f);
                    candidates.insert(0, f);
                }
                let candidates = if candidates.is_empty() {
                    vec![None]
                } else {
                    candidates.into_iter().map(Some).collect()
                };
                runs.push((o, run, candidates));
                start = end + 1;
            }
        }
        if !collides {
            let faces = assignment_of(&qp.obstacles, &qp.faces, qp.m, qp.n, &points);
            let (polished, _) = restrict(&qp, &faces)?;
            let (controls, faces) = if map_status(polished.status).is_solved() {
                (polished.controls, faces)
            } else {
                (controls, faces)
            };
            out.cost = Some(qp.cost(&controls));
            out.states = qp.rollout(&controls);
            out.controls = controls;
            out.faces = faces;
            out.outcome = "collision_free".into();
            return Ok(out);
        }
        if runs.is_empty() || out.rounds >= max_rounds || crate::deadline::expired() {
            if runs.is_empty() {
                out.outcome = "stuck".into();
            }
            return Ok(out);
        }
        out.rounds += 1;
        let rows_of = |choice: &[usize]| -> Vec<FaceRow> {
            let mut all = rows.clone();
            for ((o, run, candidates), &c) in runs.iter().zip(choice) {
                let ob = &qp.obstacles[*o];
                for &i in run {
                    let face = candidates[c].unwrap_or_else(|| {
                        most_outside(ob, &qp.faces[*o], ob.project(&points[i]))
                            .face(ob)
                            .expect("most_outside fits its obstacle")
                    });
                    all.push(FaceRow {
                        pair: qp.pair(i * n_obs + *o),
                        face,
                        margin: FACE_MARGIN,
                    });
                }
            }
            all
        };
        // The first choice of every run; if the program is infeasible, each run's other
        // faces in turn, one run at a time (the first choice that admits a path is kept).
        let mut choice = vec![0; runs.len()];
        let mut next = qp.solve_accurate(&rows_of(&choice))?;
        'greedy: for r in 0..runs.len() {
            if map_status(next.status).is_solved() {
                break;
            }
            for c in 1..runs[r].2.len() {
                choice[r] = c;
                next = qp.solve_accurate(&rows_of(&choice))?;
                if map_status(next.status).is_solved() {
                    break 'greedy;
                }
            }
            choice[r] = 0;
        }
        if !map_status(next.status).is_solved() {
            out.outcome = "stuck".into();
            return Ok(out);
        }
        rows = rows_of(&choice);
        for row in &rows {
            held[row.pair.instant * n_obs + row.pair.obstacle] = Some(row.face);
        }
        out.held = rows.len();
        controls = next.controls;
    }
}
