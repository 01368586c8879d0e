//! Face assignments: which face of each obstacle a path is outside of at each checked instant
//! (its class: a convex restriction of the free space).

use nalgebra::SVector;
use ocp::integrator::ZeroOrderHold;
use ocp::obstacles::{Face, Obstacle, Shape};
use ocp::{Problem, System};
use serde::{Deserialize, Serialize};

use super::program::checked_states;
use crate::error::ReferenceError;

/// The face held at one (instant, obstacle) pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum HeldFace {
    /// Face `index` of a box or polygon ([`Obstacle::faces`]).
    Face {
        /// Index into [`Obstacle::faces`].
        index: usize,
    },
    /// A disc: its tangent at polar angle `angle` (radians) about the centre.
    Tangent {
        /// Polar angle of the tangent point.
        angle: f64,
    },
}

impl HeldFace {
    /// The half-plane this entry imposes on `obstacle` ("outside": normal · p >= offset), or
    /// `None` when it does not fit the obstacle (an index out of range, a tangent of a box or
    /// polygon, a face index of a disc).
    pub fn face(&self, obstacle: &Obstacle) -> Option<Face> {
        match (*self, &obstacle.shape) {
            (Self::Face { index }, Shape::Box { .. } | Shape::Polygon { .. }) => {
                obstacle.faces().get(index).copied()
            }
            (Self::Tangent { angle }, Shape::Disc { center, radius }) if angle.is_finite() => {
                Some(tangent(*center, *radius, angle))
            }
            _ => None,
        }
    }
}

/// The tangent of a disc at polar angle `angle`: outside it implies outside the disc.
pub(crate) fn tangent(center: [f64; 2], radius: f64, angle: f64) -> Face {
    let normal = [angle.cos(), angle.sin()];
    Face {
        normal,
        offset: normal[0] * center[0] + normal[1] * center[1] + radius,
    }
}

/// For every checked instant of every step and every obstacle, the face held.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FaceAssignment {
    /// Steps N.
    pub n_steps: usize,
    /// Checked instants per step m (instant j = 1..m of step k is t_k + j dt / m).
    pub checks_per_step: usize,
    /// Obstacles.
    pub n_obstacles: usize,
    /// Entry ((k m) + (j - 1)) n_obstacles + o (see [`FaceAssignment::get`]); empty when
    /// there is no path (or no obstacle).
    pub faces: Vec<HeldFace>,
}

impl FaceAssignment {
    /// The face held by obstacle `o` at instant j (1..=m) of step k.
    pub fn get(&self, k: usize, j: usize, o: usize) -> Option<HeldFace> {
        if j == 0 || j > self.checks_per_step || o >= self.n_obstacles {
            return None;
        }
        self.faces
            .get((k * self.checks_per_step + j - 1) * self.n_obstacles + o)
            .copied()
    }

    /// No entry.
    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    /// Whether it has the shape of `n` steps of `problem`'s obstacles and every entry fits
    /// its obstacle.
    pub(crate) fn fits(&self, obstacles: &[Obstacle], n: usize, m: usize) -> bool {
        self.n_steps == n
            && self.checks_per_step == m
            && self.n_obstacles == obstacles.len()
            && self.faces.len() == n * m * obstacles.len()
            && self
                .faces
                .iter()
                .enumerate()
                .all(|(p, f)| f.face(&obstacles[p % obstacles.len()]).is_some())
    }
}

/// The face of `obstacle` that point `p` is most outside of (a box or polygon), or the
/// tangent at p's polar angle (a disc; angle 0 at the centre).
pub(crate) fn most_outside(obstacle: &Obstacle, faces: &[Face], p: [f64; 2]) -> HeldFace {
    match &obstacle.shape {
        Shape::Disc { center, .. } => HeldFace::Tangent {
            angle: polar_angle(*center, p),
        },
        _ => {
            let index = faces
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.outside_by(p).total_cmp(&b.1.outside_by(p)))
                .map_or(0, |(i, _)| i);
            HeldFace::Face { index }
        }
    }
}

/// atan2 of p - c (0 at the centre).
pub(crate) fn polar_angle(c: [f64; 2], p: [f64; 2]) -> f64 {
    let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
    if dx == 0.0 && dy == 0.0 {
        0.0
    } else {
        dy.atan2(dx)
    }
}

/// The class of a path: for each checked instant and obstacle the face its checked state is
/// most outside of (a disc: the tangent at the state's polar angle), the checked states being
/// those of [`ocp::CollisionChecker`] with the exact zero-order hold between the knots
/// `states` (N + 1) under `controls` (N). Linear systems only.
pub fn face_assignment<const NX: usize, const NU: usize, S: System<NX, NU>>(
    problem: &Problem<NX, NU, S>,
    states: &[SVector<f64, NX>],
    controls: &[SVector<f64, NU>],
) -> Result<FaceAssignment, ReferenceError> {
    let lin = problem
        .system
        .linear_form()
        .ok_or(ReferenceError::NotLinear(problem.system.name()))?;
    if states.len() != controls.len() + 1 {
        return Err(ReferenceError::BadProblem(
            "a path has one more state than controls",
        ));
    }
    let m = problem.obstacles.checks_per_step().max(1) as usize;
    let between: Vec<_> = (1..m)
        .map(|j| {
            let zoh = ZeroOrderHold::new(&lin.a, &lin.b, problem.dt * j as f64 / m as f64);
            (zoh.ad, zoh.bd)
        })
        .collect();
    let obstacles = problem.obstacles.as_slice();
    for o in obstacles {
        if o.axes[0] >= NX || o.axes[1] >= NX {
            return Err(ReferenceError::BadProblem(
                "obstacle axes must be state coordinates",
            ));
        }
    }
    let faces: Vec<Vec<Face>> = obstacles.iter().map(Obstacle::faces).collect();
    let points = checked_states(m, &between, states, controls);
    Ok(assignment_of(obstacles, &faces, m, controls.len(), &points))
}

/// The most-outside assignment of checked states `points` (N m of them).
pub(crate) fn assignment_of<const NX: usize>(
    obstacles: &[Obstacle],
    faces: &[Vec<Face>],
    m: usize,
    n: usize,
    points: &[SVector<f64, NX>],
) -> FaceAssignment {
    let held = points
        .iter()
        .flat_map(|x| {
            obstacles
                .iter()
                .zip(faces)
                .map(move |(o, f)| most_outside(o, f, o.project(x)))
        })
        .collect();
    FaceAssignment {
        n_steps: n,
        checks_per_step: m,
        n_obstacles: obstacles.len(),
        faces: held,
    }
}
