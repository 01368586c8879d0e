//! Conversion of caller coordinates to the viewer's `f32`, with validation.

use crate::error::VizError;

/// A point of the phase plane, in the problem's units.
pub type Point = [f64; 2];

/// `p` as `f32`, or an error naming `entity` if a coordinate is not finite.
pub fn to_f32(entity: &str, p: Point) -> Result<[f32; 2], VizError> {
    if p.iter().all(|c| c.is_finite()) {
        Ok([p[0] as f32, p[1] as f32])
    } else {
        Err(invalid(entity, format!("non-finite point {p:?}")))
    }
}

/// All of `points` as `f32` (see [`to_f32`]).
pub fn all_to_f32(entity: &str, points: &[Point]) -> Result<Vec<[f32; 2]>, VizError> {
    points.iter().map(|p| to_f32(entity, *p)).collect()
}

/// A closed polygon of `segments` edges approximating the circle (`segments + 1` vertices,
/// the last equal to the first).
pub fn circle(center: [f32; 2], radius: f32, segments: usize) -> Vec<[f32; 2]> {
    (0..=segments)
        .map(|k| {
            let a = std::f32::consts::TAU * (k % segments) as f32 / segments as f32;
            [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
        })
        .collect()
}

pub(crate) fn invalid(entity: &str, message: impl Into<String>) -> VizError {
    VizError::InvalidInput {
        entity: entity.to_owned(),
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_is_closed_and_on_the_radius() {
        let c = circle([1.0, 1.0], 0.1, 16);
        assert_eq!(c.len(), 17);
        assert_eq!(c.first(), c.last());
        for p in &c {
            let r = ((p[0] - 1.0).powi(2) + (p[1] - 1.0).powi(2)).sqrt();
            assert!((r - 0.1).abs() < 1e-6, "{r}");
        }
    }

    #[test]
    fn non_finite_points_are_rejected() {
        assert!(to_f32("x", [f64::NAN, 0.0]).is_err());
        assert_eq!(to_f32("x", [1.5, -2.0]).ok(), Some([1.5, -2.0]));
    }
}
