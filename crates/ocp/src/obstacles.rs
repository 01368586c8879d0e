//! Obstacles: the paper's x(t) ∈ X as a non-convex free space.
//!
//! An [`Obstacle`] lives in the plane of two state coordinates (its `axes`) and forbids the
//! open interior of its shape there: a state collides when its projection onto the axes lies
//! strictly inside (the boundary is free). Shapes are axis-aligned boxes (two comparisons per
//! axis), convex polygons (their half-planes) and discs (a squared distance); no check
//! allocates. [`Obstacles`] is a problem's set of them plus the number of instants per step
//! at which planners and references check it (`[collision] checks_per_step`).
//!
//! Every shape but the disc is the intersection of finitely many [`Face`]s, and "outside the
//! obstacle" is the disjunction "outside at least one face": the branch and bound of the
//! reference crate branches on it. A disc has an inscribed polygon (outside the disc implies
//! outside it: a relaxation, valid for lower bounds) and a circumscribed one (outside it
//! implies outside the disc: a restriction, valid for upper bounds).

use nalgebra::SVector;

/// The default `[collision] checks_per_step`: each step of dt is checked at dt/4, dt/2,
/// 3 dt/4 and dt. At one check per step an optimum cuts through a thin wall between two
/// knots; four keeps the corner cutting of the shipped scenes below a few per cent of a step's
/// travel (the dense re-check at 16 times this resolution reports what is left).
pub const DEFAULT_CHECKS_PER_STEP: u32 = 4;

/// Re-check factor: every reported path is re-checked at this many times its
/// `checks_per_step`, and the report prints the worst penetration depth found.
pub const DENSE_RECHECK_FACTOR: u32 = 16;

/// One face of a convex shape: the half-plane `normal · p <= offset` holds inside, and the
/// point is outside this face when `normal · p >= offset` (`normal` has unit length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Face {
    /// The outward unit normal.
    pub normal: [f64; 2],
    /// The face's offset along the normal.
    pub offset: f64,
}

impl Face {
    /// The face through `a` and `b` of a counter-clockwise polygon (interior on the left).
    fn through(a: [f64; 2], b: [f64; 2]) -> Self {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        let normal = [dy / len, -dx / len];
        Self {
            normal,
            offset: normal[0] * a[0] + normal[1] * a[1],
        }
    }

    /// Signed distance of `p` outside this face (negative inside the half-plane).
    #[inline]
    pub fn outside_by(&self, p: [f64; 2]) -> f64 {
        self.normal[0] * p[0] + self.normal[1] * p[1] - self.offset
    }
}

/// The shape of an obstacle in its plane.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// An axis-aligned box `min < p < max` (open).
    Box {
        /// Lower corner.
        min: [f64; 2],
        /// Upper corner.
        max: [f64; 2],
    },
    /// A disc `|p - center| < radius` (open).
    Disc {
        /// Centre.
        center: [f64; 2],
        /// Radius (> 0).
        radius: f64,
    },
    /// A convex polygon: the hull of its vertices, counter-clockwise, and one face per edge.
    Polygon {
        /// The hull's vertices, counter-clockwise, without collinear points.
        vertices: Vec<[f64; 2]>,
        /// One face per edge (vertex k to vertex k + 1).
        faces: Vec<Face>,
    },
}

/// An obstacle: a name, the two state coordinates it lives in and its shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Label for reports and the viewer (`obstacle<k>` when the file gives none).
    pub name: String,
    /// The state coordinates of its plane.
    pub axes: [usize; 2],
    /// Its shape in that plane.
    pub shape: Shape,
}

impl Obstacle {
    /// The projection of `x` onto this obstacle's plane.
    #[inline]
    pub fn project<const NX: usize>(&self, x: &SVector<f64, NX>) -> [f64; 2] {
        [x[self.axes[0]], x[self.axes[1]]]
    }

    /// Whether `p` lies in the open interior.
    #[inline]
    pub fn contains_point(&self, p: [f64; 2]) -> bool {
        match &self.shape {
            Shape::Box { min, max } => {
                p[0] > min[0] && p[0] < max[0] && p[1] > min[1] && p[1] < max[1]
            }
            Shape::Disc { center, radius } => {
                let (dx, dy) = (p[0] - center[0], p[1] - center[1]);
                dx * dx + dy * dy < radius * radius
            }
            Shape::Polygon { faces, .. } => faces.iter().all(|f| f.outside_by(p) < 0.0),
        }
    }

    /// Whether state `x` collides with this obstacle.
    #[inline]
    pub fn contains<const NX: usize>(&self, x: &SVector<f64, NX>) -> bool {
        self.contains_point(self.project(x))
    }

    /// How deep `p` lies inside: its distance to the boundary (0 outside or on it).
    pub fn penetration_point(&self, p: [f64; 2]) -> f64 {
        let depth = match &self.shape {
            Shape::Disc { center, radius } => radius - (p[0] - center[0]).hypot(p[1] - center[1]),
            _ => self
                .faces()
                .iter()
                .map(|f| -f.outside_by(p))
                .fold(f64::INFINITY, f64::min),
        };
        depth.max(0.0)
    }

    /// The faces of a box or polygon (a box: x >= max0, x <= min0, y >= max1, y <= min1, in
    /// that order); a disc has none (see [`Obstacle::inscribed_faces`]).
    pub fn faces(&self) -> Vec<Face> {
        match &self.shape {
            Shape::Box { min, max } => vec![
                Face {
                    normal: [1.0, 0.0],
                    offset: max[0],
                },
                Face {
                    normal: [-1.0, 0.0],
                    offset: -min[0],
                },
                Face {
                    normal: [0.0, 1.0],
                    offset: max[1],
                },
                Face {
                    normal: [0.0, -1.0],
                    offset: -min[1],
                },
            ],
            Shape::Polygon { faces, .. } => faces.clone(),
            Shape::Disc { .. } => Vec::new(),
        }
    }

    /// Faces whose intersection lies inside the obstacle (a disc: the regular `sides`-gon
    /// inscribed in it; a box or polygon: its own faces). Outside the obstacle implies
    /// outside at least one of them: imposing them is a relaxation (lower bounds).
    pub fn inscribed_faces(&self, sides: usize) -> Vec<Face> {
        match &self.shape {
            Shape::Disc { center, radius } => regular_polygon(*center, *radius, sides, false),
            _ => self.faces(),
        }
    }

    /// Faces whose intersection contains the obstacle (a disc: the regular `sides`-gon
    /// circumscribed about it; a box or polygon: its own faces). Outside one of them implies
    /// outside the obstacle: imposing them is a restriction (upper bounds).
    pub fn circumscribed_faces(&self, sides: usize) -> Vec<Face> {
        match &self.shape {
            Shape::Disc { center, radius } => regular_polygon(*center, *radius, sides, true),
            _ => self.faces(),
        }
    }

    /// Whether the shape is exactly the intersection of its faces (not a disc).
    pub fn is_polyhedral(&self) -> bool {
        !matches!(self.shape, Shape::Disc { .. })
    }

    /// The outline as a closed polyline (a disc by `sides` points on its circle), for plots.
    pub fn outline(&self, sides: usize) -> Vec<[f64; 2]> {
        let mut pts = match &self.shape {
            Shape::Box { min, max } => vec![
                [min[0], min[1]],
                [max[0], min[1]],
                [max[0], max[1]],
                [min[0], max[1]],
            ],
            Shape::Polygon { vertices, .. } => vertices.clone(),
            Shape::Disc { center, radius } => (0..sides)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / sides as f64;
                    [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
                })
                .collect(),
        };
        pts.push(pts[0]);
        pts
    }
}

/// The regular `sides`-gon inscribed in (or circumscribed about) a disc, as faces.
fn regular_polygon(center: [f64; 2], radius: f64, sides: usize, circumscribed: bool) -> Vec<Face> {
    let half = std::f64::consts::PI / sides as f64;
    let apothem = if circumscribed {
        radius
    } else {
        radius * half.cos()
    };
    (0..sides)
        .map(|k| {
            let a = 2.0 * half * k as f64;
            let normal = [a.cos(), a.sin()];
            Face {
                normal,
                offset: normal[0] * center[0] + normal[1] * center[1] + apothem,
            }
        })
        .collect()
}

/// The convex hull of `points`, counter-clockwise, without collinear points (Andrew's
/// monotone chain); fewer than three points when they are all collinear.
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

impl Shape {
    /// A convex polygon from any points whose hull has at least three corners.
    pub fn polygon(points: &[[f64; 2]]) -> Option<Self> {
        let vertices = convex_hull(points);
        if vertices.len() < 3 {
            return None;
        }
        let faces = (0..vertices.len())
            .map(|k| Face::through(vertices[k], vertices[(k + 1) % vertices.len()]))
            .collect();
        Some(Self::Polygon { vertices, faces })
    }
}

/// A problem's obstacles and how densely each step is checked against them.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacles {
    list: Vec<Obstacle>,
    checks_per_step: u32,
}

impl Default for Obstacles {
    fn default() -> Self {
        Self {
            list: Vec::new(),
            checks_per_step: DEFAULT_CHECKS_PER_STEP,
        }
    }
}

impl Obstacles {
    /// A set of obstacles checked at `checks_per_step` instants of each step (>= 1).
    pub fn new(list: Vec<Obstacle>, checks_per_step: u32) -> Self {
        assert!(checks_per_step >= 1, "checks_per_step must be at least 1");
        Self {
            list,
            checks_per_step,
        }
    }

    /// No obstacle: the free space is the state box.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// How many.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// The obstacles.
    pub fn iter(&self) -> std::slice::Iter<'_, Obstacle> {
        self.list.iter()
    }

    /// The obstacles as a slice.
    pub fn as_slice(&self) -> &[Obstacle] {
        &self.list
    }

    /// Each step of dt is checked at t_k + j dt / m, j = 1..m (the last is the knot).
    pub fn checks_per_step(&self) -> u32 {
        self.checks_per_step
    }

    /// Whether state `x` collides with any obstacle (lies in an open interior).
    #[inline]
    pub fn collides<const NX: usize>(&self, x: &SVector<f64, NX>) -> bool {
        self.list.iter().any(|o| o.contains(x))
    }

    /// The deepest penetration of `x` into any obstacle (0 when free).
    pub fn penetration<const NX: usize>(&self, x: &SVector<f64, NX>) -> f64 {
        self.list
            .iter()
            .map(|o| o.penetration_point(o.project(x)))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxed() -> Obstacle {
        Obstacle {
            name: "wall".into(),
            axes: [0, 1],
            shape: Shape::Box {
                min: [-0.1, 0.3],
                max: [0.4, 0.6],
            },
        }
    }

    #[test]
    fn the_boundary_is_free_and_the_interior_collides() {
        let o = boxed();
        assert!(o.contains_point([0.0, 0.5]));
        assert!(!o.contains_point([-0.1, 0.5]), "a face is free");
        assert!(!o.contains_point([0.4, 0.6]), "a corner is free");
        assert!(!o.contains_point([0.5, 0.5]));
        assert!((o.penetration_point([0.0, 0.5]) - 0.1).abs() < 1e-15);
        assert_eq!(o.penetration_point([1.0, 1.0]), 0.0);
    }

    #[test]
    fn a_polygon_agrees_with_the_box_it_spans() {
        let b = boxed();
        let p = Obstacle {
            shape: Shape::polygon(&[[-0.1, 0.3], [0.4, 0.3], [0.4, 0.6], [-0.1, 0.6], [0.1, 0.4]])
                .expect("a hull"),
            ..boxed()
        };
        let Shape::Polygon { vertices, .. } = &p.shape else {
            panic!("a polygon")
        };
        assert_eq!(vertices.len(), 4, "the interior point is not a corner");
        for i in 0..40 {
            for j in 0..40 {
                let q = [-0.3 + 0.02 * i as f64, 0.1 + 0.0175 * j as f64];
                assert_eq!(b.contains_point(q), p.contains_point(q), "at {q:?}");
                assert!((b.penetration_point(q) - p.penetration_point(q)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn collinear_points_have_no_polygon() {
        assert!(Shape::polygon(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).is_none());
        assert!(Shape::polygon(&[[0.0, 0.0], [1.0, 0.0]]).is_none());
    }

    #[test]
    fn a_disc_lies_between_its_inscribed_and_circumscribed_polygons() {
        let d = Obstacle {
            name: "d".into(),
            axes: [0, 1],
            shape: Shape::Disc {
                center: [1.0, -2.0],
                radius: 0.5,
            },
        };
        let inside_all = |faces: &[Face], p| faces.iter().all(|f| f.outside_by(p) < 0.0);
        let inner = d.inscribed_faces(16);
        let outer = d.circumscribed_faces(16);
        for k in 0..400 {
            let a = k as f64 * 0.37;
            let r = 0.3 + 0.3 * ((k * 7) % 11) as f64 / 11.0;
            let p = [1.0 + r * a.cos(), -2.0 + r * a.sin()];
            if inside_all(&inner, p) {
                assert!(d.contains_point(p), "inscribed ⊂ disc at {p:?}");
            }
            if d.contains_point(p) {
                assert!(inside_all(&outer, p), "disc ⊂ circumscribed at {p:?}");
            }
        }
    }

    #[test]
    fn states_project_onto_the_axes() {
        let o = Obstacle {
            axes: [2, 0],
            ..boxed()
        };
        let x = SVector::<f64, 3>::new(0.5, 9.0, 0.0);
        assert!(o.contains(&x));
        let set = Obstacles::new(vec![o], 4);
        assert!(set.collides(&x));
        assert!(!set.collides(&SVector::<f64, 3>::new(0.5, 9.0, 0.5)));
    }
}
