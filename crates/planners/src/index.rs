//! The index of a search planner's active nodes in its metric space: the k-d tree of
//! [`crate::kd`] or a linear scan, as `nearest` says. Both answer every query identically
//! (the lowest item among the nearest, every point within a radius), so the choice changes
//! the speed, never the tree.

use crate::kd::{KdIndex, dist2};
use crate::settings::NearestKind;

/// Points in R^D by item, searchable by nearest neighbour and by radius.
#[derive(Debug, Clone)]
pub(crate) enum MetricIndex<const D: usize> {
    /// The k-d tree.
    Kd(KdIndex<D>),
    /// Every point in a vector, scanned.
    Linear(Vec<(u32, [f64; D])>),
}

impl<const D: usize> MetricIndex<D> {
    /// An empty index of `kind` with room for `capacity` points.
    pub(crate) fn new(kind: NearestKind, capacity: usize) -> Self {
        match kind {
            NearestKind::KdTree => Self::Kd(KdIndex::with_capacity(capacity)),
            NearestKind::Linear => Self::Linear(Vec::with_capacity(capacity)),
        }
    }

    /// Add `item` at `p`.
    #[inline]
    pub(crate) fn insert(&mut self, item: u32, p: &[f64; D]) {
        match self {
            Self::Kd(kd) => kd.insert(item, p),
            Self::Linear(v) => v.push((item, *p)),
        }
    }

    /// Remove `item` stored at `p`; whether it was there.
    #[inline]
    pub(crate) fn remove(&mut self, item: u32, p: &[f64; D]) -> bool {
        match self {
            Self::Kd(kd) => kd.remove(item, p),
            Self::Linear(v) => match v.iter().position(|&(i, _)| i == item) {
                Some(k) => {
                    v.swap_remove(k);
                    true
                }
                None => false,
            },
        }
    }

    /// Whether a point equal to `p` is stored.
    #[inline]
    pub(crate) fn contains(&self, p: &[f64; D]) -> bool {
        match self {
            Self::Kd(kd) => kd.contains(p),
            Self::Linear(v) => v.iter().any(|(_, q)| q == p),
        }
    }

    /// The lowest item among the points nearest to `q`, with its squared distance.
    #[inline]
    pub(crate) fn nearest(&self, q: &[f64; D]) -> Option<(u32, f64)> {
        match self {
            Self::Kd(kd) => kd.nearest(q),
            Self::Linear(v) => {
                let mut best: Option<(u32, f64)> = None;
                for (i, p) in v {
                    let d = dist2(q, p);
                    if best.is_none_or(|(j, e)| d < e || (d == e && *i < j)) {
                        best = Some((*i, d));
                    }
                }
                best
            }
        }
    }

    /// Call `f(item, squared distance)` for every point within squared distance `r2` of `q`.
    #[inline]
    pub(crate) fn within<F: FnMut(u32, f64)>(&self, q: &[f64; D], r2: f64, mut f: F) {
        match self {
            Self::Kd(kd) => kd.within(q, r2, f),
            Self::Linear(v) => {
                for (i, p) in v {
                    let d = dist2(q, p);
                    if d <= r2 {
                        f(*i, d);
                    }
                }
            }
        }
    }

    /// Call `f(item, point)` for every point inside the closed box [`lo`, `hi`].
    #[inline]
    pub(crate) fn in_box<F: FnMut(u32, &[f64; D])>(&self, lo: &[f64; D], hi: &[f64; D], mut f: F) {
        match self {
            Self::Kd(kd) => kd.in_box(lo, hi, f),
            Self::Linear(v) => {
                for (i, p) in v {
                    if (0..D).all(|k| p[k] >= lo[k] && p[k] <= hi[k]) {
                        f(*i, p);
                    }
                }
            }
        }
    }

    /// Replace the contents with `points`.
    pub(crate) fn build_from(&mut self, points: impl IntoIterator<Item = (u32, [f64; D])>) {
        match self {
            Self::Kd(kd) => kd.build_from(points),
            Self::Linear(v) => {
                v.clear();
                v.extend(points);
            }
        }
    }

    /// Remove every point (keeps the storage).
    pub(crate) fn clear(&mut self) {
        match self {
            Self::Kd(kd) => kd.clear(),
            Self::Linear(v) => v.clear(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Random inserts, removals and queries: both kinds answer alike.
    #[test]
    fn kd_tree_and_linear_scan_answer_alike() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut kd = MetricIndex::<3>::new(NearestKind::KdTree, 16);
        let mut lin = MetricIndex::<3>::new(NearestKind::Linear, 16);
        let mut points = Vec::new();
        for item in 0..2000u32 {
            // A coarse lattice, so ties and duplicates happen.
            let p = [0, 1, 2].map(|_| f64::from(rng.random_range(0..6_i32)) * 0.5);
            kd.insert(item, &p);
            lin.insert(item, &p);
            points.push(p);
            if item % 3 == 0 {
                let k = rng.random_range(0..points.len());
                assert_eq!(
                    kd.remove(k as u32, &points[k]),
                    lin.remove(k as u32, &points[k])
                );
            }
            let q = [0, 1, 2].map(|_| rng.random::<f64>() * 3.0);
            assert_eq!(kd.nearest(&q), lin.nearest(&q));
            assert_eq!(kd.contains(&p), lin.contains(&p));
            let (mut a, mut b) = (Vec::new(), Vec::new());
            kd.within(&q, 0.6, |i, d| a.push((i, d.to_bits())));
            lin.within(&q, 0.6, |i, d| b.push((i, d.to_bits())));
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b);
            let (lo, hi) = ([q[0] - 0.5, 0.0, 0.5], [q[0] + 0.5, 1.5, 2.5]);
            let (mut a, mut b) = (Vec::new(), Vec::new());
            kd.in_box(&lo, &hi, |i, _| a.push(i));
            lin.in_box(&lo, &hi, |i, _| b.push(i));
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b);
        }
    }
}
