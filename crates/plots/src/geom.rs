//! Data-space helpers: bounding boxes, breaking curves at non-finite points, clipping to the
//! view, quantiles.

/// A growing bounding box of finite points.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Extent {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Default for Extent {
    fn default() -> Self {
        Extent {
            x: (f64::INFINITY, f64::NEG_INFINITY),
            y: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }
}

impl Extent {
    /// Adds a point if both coordinates are finite.
    pub fn add(&mut self, p: [f64; 2]) {
        if p[0].is_finite() && p[1].is_finite() {
            self.add_x(p[0]);
            self.add_y(p[1]);
        }
    }

    /// Adds an x value if finite.
    pub fn add_x(&mut self, x: f64) {
        if x.is_finite() {
            self.x = (self.x.0.min(x), self.x.1.max(x));
        }
    }

    /// Adds a y value if finite.
    pub fn add_y(&mut self, y: f64) {
        if y.is_finite() {
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
    }

    /// True once a finite point (or an x and a y) has been added.
    pub fn is_set(&self) -> bool {
        self.x.0 <= self.x.1 && self.y.0 <= self.y.1
    }
}

/// True if both coordinates are finite.
pub(crate) fn finite(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

/// The maximal runs of consecutive finite points (a curve is broken at NaN/∞).
pub(crate) fn finite_runs(points: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for &p in points {
        if finite(p) {
            cur.push(p);
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// A view rectangle for clipping: (x_min, x_max, y_min, y_max).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rect {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Rect {
    /// True if the point lies in the rectangle (borders included).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] >= self.x.0 && p[0] <= self.x.1 && p[1] >= self.y.0 && p[1] <= self.y.1
    }

    /// The part of segment a–b inside the rectangle (Liang–Barsky), if any.
    pub fn clip_segment(&self, a: [f64; 2], b: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let mut t0: f64 = 0.0;
        let mut t1: f64 = 1.0;
        for (p, q) in [
            (-dx, a[0] - self.x.0),
            (dx, self.x.1 - a[0]),
            (-dy, a[1] - self.y.0),
            (dy, self.y.1 - a[1]),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 {
                    return None;
                }
            }
        }
        // Unclipped ends are returned exactly, so consecutive segments still join.
        let p = if t0 > 0.0 {
            [a[0] + t0 * dx, a[1] + t0 * dy]
        } else {
            a
        };
        let q = if t1 < 1.0 {
            [a[0] + t1 * dx, a[1] + t1 * dy]
        } else {
            b
        };
        Some((p, q))
    }

    /// The pieces of a polyline inside the rectangle, each a polyline of its own; non-finite
    /// points break the line.
    pub fn clip_polyline(&self, points: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
        let mut out: Vec<Vec<[f64; 2]>> = Vec::new();
        for run in finite_runs(points) {
            if run.len() == 1 {
                if self.contains(run[0]) {
                    out.push(run);
                }
                continue;
            }
            let mut cur: Vec<[f64; 2]> = Vec::new();
            for w in run.windows(2) {
                match self.clip_segment(w[0], w[1]) {
                    Some((p, q)) => {
                        if cur.last() != Some(&p) {
                            if !cur.is_empty() {
                                out.push(std::mem::take(&mut cur));
                            }
                            cur.push(p);
                        }
                        cur.push(q);
                    }
                    None => {
                        if !cur.is_empty() {
                            out.push(std::mem::take(&mut cur));
                        }
                    }
                }
            }
            if !cur.is_empty() {
                out.push(cur);
            }
        }
        out
    }
}

impl Rect {
    /// The part of a polygon inside the rectangle (Sutherland–Hodgman; exact for the convex
    /// shapes drawn here). Non-finite vertices are dropped first.
    pub fn clip_polygon(&self, polygon: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let mut pts: Vec<[f64; 2]> = polygon.iter().copied().filter(|p| finite(*p)).collect();
        // The four boundary lines: coordinate index, value, and which side is inside.
        let edges = [
            (0, self.x.0, true),
            (0, self.x.1, false),
            (1, self.y.0, true),
            (1, self.y.1, false),
        ];
        for (axis, c, keep_above) in edges {
            if pts.is_empty() {
                break;
            }
            let inside = |p: [f64; 2]| {
                if keep_above {
                    p[axis] >= c
                } else {
                    p[axis] <= c
                }
            };
            let cross = |a: [f64; 2], b: [f64; 2]| {
                let t = (c - a[axis]) / (b[axis] - a[axis]);
                let mut p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                p[axis] = c;
                p
            };
            let input = std::mem::take(&mut pts);
            let mut prev = input[input.len() - 1];
            for &cur in &input {
                let (ci, pi) = (inside(cur), inside(prev));
                if ci {
                    if !pi {
                        pts.push(cross(prev, cur));
                    }
                    pts.push(cur);
                } else if pi {
                    pts.push(cross(prev, cur));
                }
                prev = cur;
            }
        }
        pts
    }
}

/// The `q`-quantile (0..=1) of sorted finite data, linear interpolation between order
/// statistics (type 7). None for empty data.
pub(crate) fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    let f = h - lo as f64;
    // Weighted sum rather than a + f * (b - a): b - a overflows for ends near ±f64::MAX.
    Some(if f == 0.0 {
        sorted[lo]
    } else {
        sorted[lo] * (1.0 - f) + sorted[hi] * f
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_break_at_nan() {
        let r = finite_runs(&[[0.0, 0.0], [1.0, f64::NAN], [2.0, 2.0], [3.0, 3.0]]);
        assert_eq!(r, vec![vec![[0.0, 0.0]], vec![[2.0, 2.0], [3.0, 3.0]]]);
    }

    #[test]
    fn clipping() {
        let r = Rect {
            x: (0.0, 1.0),
            y: (0.0, 1.0),
        };
        assert_eq!(
            r.clip_segment([-1.0, 0.5], [2.0, 0.5]),
            Some(([0.0, 0.5], [1.0, 0.5]))
        );
        assert_eq!(r.clip_segment([2.0, 2.0], [3.0, 3.0]), None);
        // In, out, in: two pieces.
        let pieces = r.clip_polyline(&[[0.5, 0.5], [0.5, 2.0], [0.6, 0.5]]);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0][0], [0.5, 0.5]);
        assert_eq!(pieces[1][1], [0.6, 0.5]);
    }

    #[test]
    fn inside_polylines_stay_whole() {
        let r = Rect {
            x: (0.0, 10.0),
            y: (-2.0, 2.0),
        };
        // Knots like k * 0.1 where a + (b - a) != b in floating point.
        let pts: Vec<[f64; 2]> = (0..60)
            .map(|k| {
                [
                    (k / 2) as f64 * 0.1 + (k % 2) as f64 * 0.1,
                    (k as f64).sin(),
                ]
            })
            .collect();
        assert_eq!(r.clip_polyline(&pts), vec![pts.clone()]);
    }

    #[test]
    fn polygon_clipping() {
        let r = Rect {
            x: (0.0, 1.0),
            y: (0.0, 1.0),
        };
        // A square half outside on the right: clipped to the left half.
        let sq = [[0.5, 0.25], [1.5, 0.25], [1.5, 0.75], [0.5, 0.75]];
        let c = r.clip_polygon(&sq);
        assert!(c.iter().all(|p| r.contains(*p)), "{c:?}");
        assert!(
            c.contains(&[1.0, 0.25]) && c.contains(&[1.0, 0.75]),
            "{c:?}"
        );
        assert!(
            r.clip_polygon(&[[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]])
                .is_empty()
        );
    }

    #[test]
    fn quantiles() {
        let d = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&d, 0.5), Some(2.5));
        assert_eq!(quantile(&d, 0.0), Some(1.0));
        assert_eq!(quantile(&d, 1.0), Some(4.0));
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[-f64::MAX, f64::MAX], 0.5), Some(0.0));
    }
}
