//! Nearest-neighbour indices over tree states (Euclidean distance on x).
//!
//! Every index answers with the **lowest tree index** among the points at minimal squared
//! distance, so the linear scan and the k-d tree grow identical trees from the same seed:
//!
//! - distances are computed by the same function ([`squared_distance`], kiddo's
//!   `SquaredEuclidean`) in both, so they are bitwise equal;
//! - the linear scan keeps the first minimum (strict `<`) in index order;
//! - the k-d tree does not store exact duplicates of a stored point (a child equal to its
//!   parent at an equilibrium, or siblings reached with the same integer control): the stored
//!   one has the lower index and would win every tie anyway.
//!
//! - points that would crowd one coordinate value in kiddo (which panics on a bucket it
//!   cannot split) are scanned linearly beside the tree, with the same tie rule.
//!
//! The one gap: kiddo does not break ties between *distinct* points at bitwise-equal distance
//! by index. For points in general position that needs a query within rounding of a
//! bisector (probability of order 1e-16 per query). It is real only for *near-duplicates*,
//! states a few ulps apart, which arise when reachable states lie on a lattice: the double
//! integrator (omega = 0) under mostly integer controls reaches the same state along
//! different control orders with different rounding. Measured over 10 seeds x 20 000
//! iterations of that system: trees identical at p = 0.5; they differ in 7 of 10 runs at
//! p = 0.1 and 10 of 10 at p = 0 (each answer is still a nearest node, one ulp-twin instead
//! of the other). On such lattices the crowding guard also sends many points to the linear
//! list, so the k-d tree slows towards a linear scan. The paper's oscillator (omega = 1) has
//! no such coincidences: its trees are identical (see the determinism tests).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use kiddo::SquaredEuclidean;
use kiddo::traits::DistanceMetric;
use nalgebra::SVector;

/// A nearest-neighbour index over points inserted with increasing tree indices.
pub trait NearestIndex<const NX: usize> {
    /// An empty index with room for `capacity` points.
    fn with_capacity(capacity: usize) -> Self
    where
        Self: Sized;

    /// Add point `x` of tree node `index` (indices must be inserted in increasing order).
    fn insert(&mut self, index: usize, x: &SVector<f64, NX>);

    /// The lowest index among the points nearest to `query`.
    ///
    /// # Panics
    /// May panic or return 0 if the index is empty.
    fn nearest(&self, query: &SVector<f64, NX>) -> usize;

    /// Number of points inserted (duplicates included).
    fn len(&self) -> usize;

    /// Whether nothing was inserted.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Squared Euclidean distance, exactly as kiddo's `SquaredEuclidean` computes it.
#[inline]
pub fn squared_distance<const NX: usize>(query: &[f64; NX], point: &[f64; NX]) -> f64 {
    <SquaredEuclidean as DistanceMetric<f64, NX>>::dist(query, point)
}

#[inline]
fn to_array<const NX: usize>(x: &SVector<f64, NX>) -> [f64; NX] {
    // `+ 0.0` turns -0.0 into +0.0 (distances are unchanged), so equal values have equal bits.
    std::array::from_fn(|i| x[i] + 0.0)
}

/// The paper's nearest neighbour: a scan over all points.
#[derive(Debug, Clone, Default)]
pub struct LinearScan<const NX: usize> {
    points: Vec<[f64; NX]>,
}

impl<const NX: usize> NearestIndex<NX> for LinearScan<NX> {
    fn with_capacity(capacity: usize) -> Self {
        Self {
            points: Vec::with_capacity(capacity),
        }
    }

    #[inline]
    fn insert(&mut self, index: usize, x: &SVector<f64, NX>) {
        debug_assert_eq!(index, self.points.len(), "indices must be consecutive");
        self.points.push(to_array(x));
    }

    #[inline]
    fn nearest(&self, query: &SVector<f64, NX>) -> usize {
        let q = to_array(query);
        let mut best = f64::INFINITY;
        let mut best_i = 0;
        for (i, p) in self.points.iter().enumerate() {
            let d = squared_distance(&q, p);
            if d < best {
                best = d;
                best_i = i;
            }
        }
        best_i
    }

    fn len(&self) -> usize {
        self.points.len()
    }
}

/// Most points of the k-d tree that may share one coordinate value on one axis, as a fraction
/// of the bucket size: kiddo panics when it must split a full bucket whose points all share
/// the coordinate on the split axis. Points beyond the limit go to a linearly scanned list.
const SHARED_PER_BUCKET: usize = 2;

/// A k-d tree (kiddo) answering exactly as [`LinearScan`] does (see the module docs).
///
/// `B` is kiddo's bucket size. Points that would crowd one coordinate value on one axis
/// (`B / 2` stored points with that value already, as on lattices) are kept in a list scanned
/// linearly instead, so kiddo never meets a bucket it cannot split. Exact duplicates are
/// detected without a set of all points: a duplicate's coordinates all occur already, so only
/// then is the tree queried for a point at distance zero.
#[derive(Debug, Clone)]
pub struct KdTreeIndex<const NX: usize, const B: usize = 32> {
    tree: kiddo::float::kdtree::KdTree<f64, u64, NX, B, u32>,
    inserted: usize,
    duplicates: usize,
    /// Per axis: how many points in `tree` have each coordinate value (bit pattern).
    axis_counts: [HashMap<u64, u32, BitsHash>; NX],
    /// Points kept out of `tree` because a coordinate value is crowded.
    overflow: Vec<(usize, [f64; NX])>,
}

impl<const NX: usize, const B: usize> KdTreeIndex<NX, B> {
    const MAX_SHARED: u32 = {
        let m = B / SHARED_PER_BUCKET;
        assert!(m >= 1, "bucket size too small");
        m as u32
    };

    /// Exact duplicates seen (not stored: the earlier copy wins every tie).
    pub fn duplicates(&self) -> usize {
        self.duplicates
    }

    /// Points kept in the linearly scanned overflow list.
    pub fn overflow_len(&self) -> usize {
        self.overflow.len()
    }
}

impl<const NX: usize, const B: usize> NearestIndex<NX> for KdTreeIndex<NX, B> {
    fn with_capacity(capacity: usize) -> Self {
        // kiddo's leaves are at least about half full, so twice the points bound the leaves.
        let tree = kiddo::float::kdtree::KdTree::with_capacity(capacity.saturating_mul(2).max(B));
        Self {
            tree,
            inserted: 0,
            duplicates: 0,
            axis_counts: std::array::from_fn(|_| {
                HashMap::with_capacity_and_hasher(capacity, BitsHash::default())
            }),
            overflow: Vec::with_capacity(capacity.min(256)),
        }
    }

    #[inline]
    fn insert(&mut self, index: usize, x: &SVector<f64, NX>) {
        self.inserted += 1;
        let p = to_array(x);
        let mut maps = self.axis_counts.iter_mut();
        let counts: [&mut u32; NX] = std::array::from_fn(|i| {
            maps.next()
                .expect("one map per axis")
                .entry(p[i].to_bits())
                .or_insert(0)
        });
        // A duplicate of a tree point has every coordinate value in the tree already. Distance
        // zero means equal coordinates up to differences below 1e-154, which no query from a
        // box of ordinary size can tell apart either.
        if counts.iter().all(|c| **c > 0)
            && self.tree.nearest_one::<SquaredEuclidean>(&p).distance == 0.0
        {
            self.duplicates += 1;
            return;
        }
        if counts.iter().any(|c| **c >= Self::MAX_SHARED) {
            // Duplicates of overflow points may land here too; harmless, the lower index wins.
            self.overflow.push((index, p));
            return;
        }
        for c in counts {
            *c += 1;
        }
        self.tree.add(&p, index as u64);
    }

    #[inline]
    fn nearest(&self, query: &SVector<f64, NX>) -> usize {
        let q = to_array(query);
        let nn = self.tree.nearest_one::<SquaredEuclidean>(&q);
        let (mut best, mut best_i) = (nn.distance, nn.item as usize);
        for (i, p) in &self.overflow {
            let d = squared_distance(&q, p);
            if d < best || (d == best && *i < best_i) {
                best = d;
                best_i = *i;
            }
        }
        best_i
    }

    fn len(&self) -> usize {
        self.inserted
    }
}

/// Hasher for f64 bit patterns: FxHash-style mixing with a murmur3 finaliser, so values with
/// zero low bits (1.0, 0.5, ...) still spread over the buckets. Deterministic (no random keys).
#[derive(Debug, Clone, Copy, Default)]
struct BitsHasher(u64);

type BitsHash = BuildHasherDefault<BitsHasher>;

impl BitsHasher {
    #[inline]
    fn add(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for BitsHasher {
    #[inline]
    fn finish(&self) -> u64 {
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }

    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut buf = [0u8; 8];
            buf[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(buf));
        }
    }

    #[inline]
    fn write_u64(&mut self, v: u64) {
        self.add(v);
    }

    #[inline]
    fn write_usize(&mut self, v: usize) {
        self.add(v as u64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn both(points: &[Vector2<f64>]) -> (LinearScan<2>, KdTreeIndex<2>) {
        let mut lin = LinearScan::with_capacity(points.len());
        let mut kd = KdTreeIndex::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            lin.insert(i, p);
            kd.insert(i, p);
        }
        (lin, kd)
    }

    #[test]
    fn linear_scan_keeps_the_lowest_index_on_ties() {
        let pts = [
            Vector2::new(1.0, 0.0),
            Vector2::new(0.0, 0.0),
            Vector2::new(0.0, 0.0),
            Vector2::new(-0.0, 0.0),
        ];
        let (lin, kd) = both(&pts);
        let q = Vector2::new(0.1, 0.0);
        assert_eq!(lin.nearest(&q), 1);
        assert_eq!(kd.nearest(&q), 1);
        assert_eq!(kd.duplicates(), 2, "-0.0 and 0.0 are the same point");
        assert_eq!(kd.len(), 4);
    }

    /// Many points on one vertical line (one shared x[0]) and many exact duplicates: without
    /// the overflow guard kiddo panics ("Too many items with the same position on one axis").
    #[test]
    fn crowded_coordinates_do_not_panic_and_match_linear() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut pts = Vec::new();
        for k in 0..2000 {
            let p = match k % 4 {
                0 => Vector2::new(0.5, rng.random::<f64>()),
                1 => Vector2::new(rng.random::<f64>(), 0.25),
                2 => Vector2::new(0.0, 0.0),
                _ => Vector2::new(rng.random::<f64>(), rng.random::<f64>()),
            };
            pts.push(p);
        }
        let (lin, kd) = both(&pts);
        assert!(kd.overflow_len() > 0, "the guard was exercised");
        for _ in 0..5000 {
            let q = Vector2::new(rng.random::<f64>() * 1.2 - 0.1, rng.random::<f64>());
            assert_eq!(lin.nearest(&q), kd.nearest(&q), "query {q:?}");
        }
    }

    #[test]
    fn kd_matches_linear_on_random_points() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let pts: Vec<_> = (0..3000)
            .map(|_| Vector2::new(rng.random::<f64>() * 4.0 - 2.0, rng.random::<f64>()))
            .collect();
        let (lin, kd) = both(&pts);
        assert_eq!(kd.overflow_len(), 0);
        for _ in 0..5000 {
            let q = Vector2::new(rng.random::<f64>() * 4.0 - 2.0, rng.random::<f64>());
            let (i, j) = (lin.nearest(&q), kd.nearest(&q));
            assert_eq!(i, j);
            // And it is the true nearest.
            let d = (pts[i] - q).norm_squared();
            assert!(
                pts.iter()
                    .all(|p| (p - q).norm_squared() >= d * (1.0 - 1e-12))
            );
        }
    }

    proptest::proptest! {
        /// Points on a coarse grid (many exact duplicates, many shared coordinate values) mixed
        /// with random ones: the k-d index answers exactly as the linear scan.
        #[test]
        fn kd_equals_linear_with_duplicates_and_shared_coordinates(
            grid in proptest::collection::vec((0u8..6, 0u8..6, proptest::bool::ANY), 1..600),
            seed in proptest::prelude::any::<u64>(),
        ) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let pts: Vec<_> = grid
                .iter()
                .map(|&(i, j, on_grid)| {
                    if on_grid {
                        Vector2::new(f64::from(i) / 4.0, f64::from(j) / 4.0)
                    } else {
                        Vector2::new(f64::from(i) / 4.0, rng.random::<f64>() * 1.5)
                    }
                })
                .collect();
            let (lin, kd) = both(&pts);
            for _ in 0..200 {
                let q = Vector2::new(rng.random::<f64>() * 1.5, rng.random::<f64>() * 1.5);
                proptest::prop_assert_eq!(lin.nearest(&q), kd.nearest(&q));
            }
        }
    }
}
