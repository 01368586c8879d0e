//! `[[obstacles]]` and `[collision]`: shapes, axes, limits, and a start and goal that are
//! not inside an obstacle.

use nalgebra::SVector;

use super::Ctx;
use crate::error::SpecError;
use crate::limits;
use crate::obstacles::{DEFAULT_CHECKS_PER_STEP, Obstacle, Obstacles, Shape};
use crate::spec::{AxisRef, ObstacleSpec, ProblemFile};

/// The validated obstacles of `spec` for a system with states `names`, start `x0` and goal
/// ball (`goal`, `goal_tol`).
pub(super) fn validate_obstacles<const NX: usize>(
    ctx: &Ctx,
    spec: &ProblemFile,
    names: &[&str],
    x0: &SVector<f64, NX>,
    goal: &SVector<f64, NX>,
    goal_tol: f64,
) -> Result<Obstacles, SpecError> {
    let checks = match spec.collision.as_ref().and_then(|c| c.checks_per_step) {
        None => DEFAULT_CHECKS_PER_STEP,
        Some(0) => return Err(ctx.err("collision.checks_per_step", "must be at least 1")),
        Some(m) if m > limits::MAX_CHECKS_PER_STEP => {
            return Err(ctx.err(
                "collision.checks_per_step",
                format!(
                    "{m} checks per step is beyond the limit of {} (MAX_CHECKS_PER_STEP, see \
                     ocp::limits)",
                    limits::MAX_CHECKS_PER_STEP
                ),
            ));
        }
        Some(m) => m,
    };
    if spec.obstacles.len() > limits::MAX_OBSTACLES {
        return Err(ctx.err(
            "obstacles",
            format!(
                "{} obstacles is beyond the limit of {} (MAX_OBSTACLES, see ocp::limits)",
                spec.obstacles.len(),
                limits::MAX_OBSTACLES
            ),
        ));
    }
    let mut list = Vec::with_capacity(spec.obstacles.len());
    for (k, o) in spec.obstacles.iter().enumerate() {
        let key = format!("obstacles[{k}]");
        let obstacle = obstacle(ctx, &key, k, o, names)?;
        let p0 = obstacle.project(x0);
        if obstacle.contains_point(p0) {
            return Err(ctx.err(
                key.clone(),
                format!(
                    "the start problem.x0 lies inside obstacle `{}` (its projection ({}, {}) on \
                     ({}, {}) is in the open interior)",
                    obstacle.name, p0[0], p0[1], names[obstacle.axes[0]], names[obstacle.axes[1]]
                ),
            ));
        }
        if ball_inside(&obstacle, obstacle.project(goal), goal_tol) {
            return Err(ctx.err(
                key.clone(),
                format!(
                    "the whole goal ball (problem.goal, radius problem.goal_tol = {goal_tol}) \
                     lies inside obstacle `{}`: no path can end in it",
                    obstacle.name
                ),
            ));
        }
        list.push(obstacle);
    }
    for j in 0..list.len() {
        if let Some(i) = (0..j).find(|&i| list[i].name == list[j].name) {
            let name = list[j].name.escape_debug().to_string();
            // Default names (`obstacle<k>`) differ from each other, so one of the two is
            // written in the file: name that one.
            let (key, why) = if spec.obstacles[j].name.is_some() {
                let other = if spec.obstacles[i].name.is_some() {
                    format!("obstacles[{i}]")
                } else {
                    format!("the default name of obstacles[{i}], which has no `name`")
                };
                (format!("obstacles[{j}].name"), other)
            } else {
                (
                    format!("obstacles[{i}].name"),
                    format!("the default name of obstacles[{j}], which has no `name`"),
                )
            };
            return Err(ctx.err(
                key,
                format!(
                    "`{name}` names two obstacles (it is also {why}); each needs its own name \
                     (reports and the viewer show them by name)"
                ),
            ));
        }
    }
    Ok(Obstacles::new(list, checks))
}

/// Whether the closed disc of `radius` about `c` lies in the obstacle's open interior.
fn ball_inside(o: &Obstacle, c: [f64; 2], radius: f64) -> bool {
    match &o.shape {
        Shape::Disc {
            center,
            radius: big,
        } => (c[0] - center[0]).hypot(c[1] - center[1]) + radius < *big,
        _ => o.faces().iter().all(|f| -f.outside_by(c) > radius),
    }
}

/// Whether a polygon's hull has an interior: an area above round-off of its extent
/// (points on a line in floating point, e.g. (1.1, 2.7), (1.2, 3.0), (1.3, 3.3), have a
/// hull of three corners whose area is a rounding error).
fn has_interior(shape: &Shape) -> bool {
    let Shape::Polygon { vertices, .. } = shape else {
        return true;
    };
    // The shoelace formula about the first vertex (no cancellation far from the origin).
    let o = vertices[0];
    let twice_area: f64 = vertices
        .windows(2)
        .map(|w| (w[0][0] - o[0]) * (w[1][1] - o[1]) - (w[0][1] - o[1]) * (w[1][0] - o[0]))
        .sum();
    let extent = |i: usize| {
        let (lo, hi) = vertices
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v[i]), hi.max(v[i]))
            });
        hi - lo
    };
    let scale = extent(0).max(extent(1));
    twice_area.abs() > 1e-9 * scale * scale
}

fn obstacle(
    ctx: &Ctx,
    key: &str,
    k: usize,
    o: &ObstacleSpec,
    names: &[&str],
) -> Result<Obstacle, SpecError> {
    let name = match &o.name {
        Some(n) => crate::problem::check_name(n).map_err(|why| {
            ctx.err(
                format!("{key}.name"),
                format!("`{}` {why}", n.escape_debug()),
            )
        })?,
        None => format!("obstacle{k}"),
    };
    let axes = match &o.axes {
        None => {
            if names.len() < 2 {
                return Err(ctx.err(
                    format!("{key}.axes"),
                    "an obstacle lives in the plane of two states, and this system has one",
                ));
            }
            [0, 1]
        }
        Some(axes) => {
            if axes.len() != 2 {
                return Err(ctx.err(
                    format!("{key}.axes"),
                    format!("must name two states (got {})", axes.len()),
                ));
            }
            let a0 = axis(ctx, &format!("{key}.axes[0]"), &axes[0], names)?;
            let a1 = axis(ctx, &format!("{key}.axes[1]"), &axes[1], names)?;
            if a0 == a1 {
                return Err(ctx.err(
                    format!("{key}.axes[1]"),
                    format!("must differ from axes[0] (both `{}`)", names[a0]),
                ));
            }
            [a0, a1]
        }
    };
    let point = |field: &str, v: &[f64]| -> Result<[f64; 2], SpecError> {
        let key = format!("{key}.{field}");
        if v.len() != 2 {
            return Err(ctx.err(
                &key,
                format!("must have 2 entries, one per axis (got {})", v.len()),
            ));
        }
        let (max, limit) = (limits::MAX_STATE_MAGNITUDE, "MAX_STATE_MAGNITUDE");
        Ok([
            ctx.bounded(&format!("{key}[0]"), v[0], max, limit)?,
            ctx.bounded(&format!("{key}[1]"), v[1], max, limit)?,
        ])
    };
    let given: Vec<&str> = [
        ("min", o.min.is_some()),
        ("max", o.max.is_some()),
        ("center", o.center.is_some()),
        ("radius", o.radius.is_some()),
        ("vertices", o.vertices.is_some()),
    ]
    .into_iter()
    .filter_map(|(n, g)| g.then_some(n))
    .collect();
    let shape = match (&o.min, &o.max, &o.center, o.radius, &o.vertices) {
        (Some(min), Some(max), None, None, None) => {
            let (min, max) = (point("min", min)?, point("max", max)?);
            for i in 0..2 {
                if min[i] >= max[i] {
                    return Err(ctx.err(
                        format!("{key}.min[{i}]"),
                        format!(
                            "must be below {key}.max[{i}] (got min {} >= max {}): a box needs \
                             a positive extent on both axes",
                            min[i], max[i]
                        ),
                    ));
                }
            }
            Shape::Box { min, max }
        }
        (None, None, Some(center), Some(radius), None) => {
            let center = point("center", center)?;
            let radius = ctx.finite(&format!("{key}.radius"), radius)?;
            if radius <= 0.0 {
                return Err(ctx.err(
                    format!("{key}.radius"),
                    format!("must be > 0 (got {radius})"),
                ));
            }
            if radius > limits::MAX_STATE_MAGNITUDE {
                return Err(ctx.err(
                    format!("{key}.radius"),
                    format!(
                        "{radius:e} is beyond the limit of {:e} (MAX_STATE_MAGNITUDE, see \
                         ocp::limits)",
                        limits::MAX_STATE_MAGNITUDE
                    ),
                ));
            }
            Shape::Disc { center, radius }
        }
        (None, None, None, None, Some(vertices)) => {
            if vertices.len() > limits::MAX_POLYGON_VERTICES {
                return Err(ctx.err(
                    format!("{key}.vertices"),
                    format!(
                        "{} vertices is beyond the limit of {} (MAX_POLYGON_VERTICES, see \
                         ocp::limits)",
                        vertices.len(),
                        limits::MAX_POLYGON_VERTICES
                    ),
                ));
            }
            let pts = vertices
                .iter()
                .enumerate()
                .map(|(i, v)| point(&format!("vertices[{i}]"), v))
                .collect::<Result<Vec<_>, _>>()?;
            if pts.len() < 3 {
                return Err(ctx.err(
                    format!("{key}.vertices"),
                    format!(
                        "a polygon needs at least three vertices (got {})",
                        pts.len()
                    ),
                ));
            }
            let collinear = || {
                ctx.err(
                    format!("{key}.vertices"),
                    "the vertices are collinear: their hull has no interior",
                )
            };
            let shape = Shape::polygon(&pts).ok_or_else(collinear)?;
            if !has_interior(&shape) {
                return Err(collinear());
            }
            shape
        }
        _ => {
            let why = if given.is_empty() {
                "gives no shape".to_string()
            } else {
                format!("gives {}", given.join(", "))
            };
            return Err(ctx.err(
                key,
                format!(
                    "{why}: an obstacle is exactly one of a box (min and max), a disc (center \
                     and radius) or a convex polygon (vertices)"
                ),
            ));
        }
    };
    Ok(Obstacle { name, axes, shape })
}

fn axis(ctx: &Ctx, key: &str, a: &AxisRef, names: &[&str]) -> Result<usize, SpecError> {
    let list = names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ");
    match a {
        AxisRef::Name(n) => names.iter().position(|s| s == n).ok_or_else(|| {
            ctx.err(
                key,
                format!(
                    "`{}` is not a state; the states are {list}",
                    n.escape_debug()
                ),
            )
        }),
        AxisRef::Index(i) => usize::try_from(*i)
            .ok()
            .filter(|&i| i < names.len())
            .ok_or_else(|| {
                ctx.err(
                    key,
                    format!(
                        "{i} is not a state index (0..{}); the states are {list}",
                        names.len()
                    ),
                )
            }),
    }
}
