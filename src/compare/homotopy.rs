//! Homotopy classes of paths among obstacles: which way round each obstacle a path goes.
//!
//! For each obstacle, the winding angle of a path about a point inside it (the centre of a
//! box or disc, the vertex mean of a polygon) in the obstacle's plane: the sum of the signed
//! angle increments between successive knots. Two paths from the same start to the same goal
//! are in the same class with respect to an obstacle when the closed loop of one and the
//! other reversed does not wind round it, i.e. when their winding angles differ by less than
//! half a turn (the difference of two paths with common ends is a whole number of turns; the
//! ends here differ by at most the goal ball, so the difference is rounded). The signature of
//! a path against a reference path is that whole number per obstacle: all zeros is the
//! reference's class.

use nalgebra::SVector;
use ocp::{Obstacle, Obstacles, Shape};

/// A point inside the obstacle (its interior is convex, so the vertex mean is inside).
fn inner_point(o: &Obstacle) -> [f64; 2] {
    match &o.shape {
        Shape::Box { min, max } => [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0],
        Shape::Disc { center, .. } => *center,
        Shape::Polygon { vertices, .. } => {
            let n = vertices.len() as f64;
            let (sx, sy) = vertices
                .iter()
                .fold((0.0, 0.0), |(a, b), v| (a + v[0], b + v[1]));
            [sx / n, sy / n]
        }
    }
}

/// The winding angle (radians) of the path through `states` about each obstacle.
pub fn winding_angles<const NX: usize>(
    obstacles: &Obstacles,
    states: &[SVector<f64, NX>],
) -> Vec<f64> {
    obstacles
        .iter()
        .map(|o| {
            let c = inner_point(o);
            let angle = |x: &SVector<f64, NX>| {
                let p = o.project(x);
                (p[1] - c[1]).atan2(p[0] - c[0])
            };
            states
                .windows(2)
                .map(|w| {
                    let d = angle(&w[1]) - angle(&w[0]);
                    // Wrap to (-pi, pi]: the knots of a collision-free path are close.
                    d - std::f64::consts::TAU
                        * ((d + std::f64::consts::PI) / std::f64::consts::TAU).floor()
                })
                .sum()
        })
        .collect()
}

/// The whole turns by which a path of winding angles `path` differs from `reference` about
/// each obstacle (0: the same side of it).
pub fn signature(path: &[f64], reference: &[f64]) -> Vec<i64> {
    path.iter()
        .zip(reference)
        .map(|(a, b)| ((a - b) / std::f64::consts::TAU).round() as i64)
        .collect()
}

/// `same` when every turn count is 0, else the obstacles it differs at, e.g. `wall:+1`.
pub fn label(obstacles: &Obstacles, signature: &[i64]) -> String {
    let parts: Vec<String> = obstacles
        .iter()
        .zip(signature)
        .filter(|(_, k)| **k != 0)
        .map(|(o, k)| format!("{}:{k:+}", o.name))
        .collect();
    if parts.is_empty() {
        "same".into()
    } else {
        parts.join(" ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn wall() -> Obstacles {
        Obstacles::new(
            vec![Obstacle {
                name: "wall".into(),
                axes: [0, 1],
                shape: Shape::Box {
                    min: [-1.0, -1.0],
                    max: [1.0, 1.0],
                },
            }],
            1,
        )
    }

    fn arc(sign: f64) -> Vec<SVector<f64, 2>> {
        (0..=20)
            .map(|k| {
                let a = std::f64::consts::PI * (1.0 - k as f64 / 20.0);
                Vector2::new(2.0 * a.cos(), sign * 2.0 * a.sin())
            })
            .collect()
    }

    #[test]
    fn paths_above_and_below_a_wall_are_a_turn_apart() {
        let above = winding_angles(&wall(), &arc(1.0));
        let below = winding_angles(&wall(), &arc(-1.0));
        assert!((above[0] + std::f64::consts::PI).abs() < 1e-12, "{above:?}");
        assert!((below[0] - std::f64::consts::PI).abs() < 1e-12, "{below:?}");
        assert_eq!(signature(&above, &below), vec![-1]);
        assert_eq!(signature(&above, &above), vec![0]);
        assert_eq!(label(&wall(), &[-1]), "wall:-1");
        assert_eq!(label(&wall(), &[0]), "same");
    }

    #[test]
    fn a_detour_on_the_same_side_is_the_same_class() {
        let mut wide = arc(1.0);
        for x in &mut wide {
            *x *= 1.5;
        }
        wide[0] = arc(1.0)[0];
        *wide.last_mut().unwrap() = *arc(1.0).last().unwrap();
        let a = winding_angles(&wall(), &wide);
        let b = winding_angles(&wall(), &arc(1.0));
        assert_eq!(signature(&a, &b), vec![0]);
    }
}
