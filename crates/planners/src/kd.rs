//! A bucketed k-d tree over points in R^D with removal, exact nearest neighbour (lowest
//! item on ties, as [`crate::LinearScan`] answers) and an allocation-free radius visit.
//!
//! kiddo answers nearest-neighbour queries fast but its radius queries allocate (a result
//! vector, or a generator's stack), and SST needs one per iteration; this tree visits the
//! points within a radius through a callback instead. Storage grows by amortised doubling
//! (two vectors: stems and fixed-size leaf buckets); queries and removals never allocate.
//!
//! A full bucket splits on its widest axis at a value that leaves points on both sides (so
//! a split always succeeds unless every point is identical); identical points beyond a full
//! bucket go to a linearly scanned overflow list.

/// Points per leaf bucket.
const BUCKET: usize = 16;
/// Marks a reference to a leaf (else a stem).
const LEAF: u32 = 1 << 31;
/// Slack of the rebuild rule (an index this small is never rebuilt for balance).
const REBUILD_MIN: usize = 64;

/// A box holding every point ever inserted below a node (removals do not shrink it, so it
/// stays a superset of the live points).
#[derive(Debug, Clone, Copy)]
struct Bounds<const D: usize> {
    lo: [f64; D],
    hi: [f64; D],
}

impl<const D: usize> Bounds<D> {
    /// No point: every distance to it is infinite.
    fn empty() -> Self {
        Self {
            lo: [f64::INFINITY; D],
            hi: [f64::NEG_INFINITY; D],
        }
    }

    #[inline]
    fn include(&mut self, p: &[f64; D]) {
        for (i, &v) in p.iter().enumerate() {
            self.lo[i] = self.lo[i].min(v);
            self.hi[i] = self.hi[i].max(v);
        }
    }

    /// Whether the box meets the closed box [`lo`, `hi`].
    #[inline]
    fn meets(&self, lo: &[f64; D], hi: &[f64; D]) -> bool {
        (0..D).all(|i| self.lo[i] <= hi[i] && self.hi[i] >= lo[i])
    }

    fn union(&self, other: &Self) -> Self {
        let mut b = *self;
        for i in 0..D {
            b.lo[i] = b.lo[i].min(other.lo[i]);
            b.hi[i] = b.hi[i].max(other.hi[i]);
        }
        b
    }

    /// A lower bound on `dist2(q, p)` for every point p in the box; rounding is monotone,
    /// so it never exceeds the computed distance of such a point.
    #[inline]
    fn dist2(&self, q: &[f64; D]) -> f64 {
        let mut s = 0.0;
        for (i, &v) in q.iter().enumerate() {
            let d = if v < self.lo[i] {
                self.lo[i] - v
            } else if v > self.hi[i] {
                v - self.hi[i]
            } else {
                0.0
            };
            s += d * d;
        }
        s
    }
}

#[derive(Debug, Clone, Copy)]
struct Stem<const D: usize> {
    dim: u32,
    split: f64,
    /// Points with `p[dim] < split`.
    left: u32,
    /// Points with `p[dim] >= split`.
    right: u32,
    /// Every point inserted below it.
    bounds: Bounds<D>,
}

#[derive(Debug, Clone, Copy)]
struct Leaf<const D: usize> {
    len: u32,
    items: [u32; BUCKET],
    points: [[f64; D]; BUCKET],
    /// Every point inserted into it.
    bounds: Bounds<D>,
}

impl<const D: usize> Leaf<D> {
    fn empty() -> Self {
        Self {
            len: 0,
            items: [0; BUCKET],
            points: [[0.0; D]; BUCKET],
            bounds: Bounds::empty(),
        }
    }
}

/// Whether `p` is inside the closed box [`lo`, `hi`].
#[inline]
fn inside<const D: usize>(p: &[f64; D], lo: &[f64; D], hi: &[f64; D]) -> bool {
    (0..D).all(|i| p[i] >= lo[i] && p[i] <= hi[i])
}

/// Squared Euclidean distance.
#[inline]
pub fn dist2<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for i in 0..D {
        let d = a[i] - b[i];
        s += d * d;
    }
    s
}

/// A k-d tree of `(item, point)` pairs (see the module docs).
#[derive(Debug, Clone)]
pub struct KdIndex<const D: usize> {
    stems: Vec<Stem<D>>,
    leaves: Vec<Leaf<D>>,
    root: u32,
    len: usize,
    overflow: Vec<(u32, [f64; D])>,
    /// Points at the last bulk build, and removals since: a rebuild follows when the index
    /// has doubled or lost half of them (amortised, so its boxes stay tight and its depth
    /// logarithmic).
    built_len: usize,
    removed: usize,
    /// The points of a bulk build (kept, so rebuilding allocates only when it grows).
    scratch: Vec<(u32, [f64; D])>,
}

impl<const D: usize> KdIndex<D> {
    /// An empty index with room for about `capacity` points before it grows.
    pub fn with_capacity(capacity: usize) -> Self {
        let leaves = (capacity / (BUCKET / 2)).max(1) + 1;
        let mut l = Vec::with_capacity(leaves);
        l.push(Leaf::empty());
        Self {
            stems: Vec::with_capacity(leaves),
            leaves: l,
            root: LEAF,
            len: 0,
            overflow: Vec::with_capacity(16),
            built_len: 0,
            removed: 0,
            scratch: Vec::new(),
        }
    }

    /// Points stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no point is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Remove every point (keeps the storage).
    pub fn clear(&mut self) {
        self.stems.clear();
        self.leaves.clear();
        self.leaves.push(Leaf::empty());
        self.root = LEAF;
        self.len = 0;
        self.overflow.clear();
        self.built_len = 0;
        self.removed = 0;
    }

    /// Where `p` lives: the leaf and a setter for the reference to it.
    #[inline]
    fn leaf_of(&self, p: &[f64; D]) -> (u32, Option<(usize, bool)>) {
        let mut r = self.root;
        let mut parent = None;
        while r & LEAF == 0 {
            let s = &self.stems[r as usize];
            let right = p[s.dim as usize] >= s.split;
            parent = Some((r as usize, right));
            r = if right { s.right } else { s.left };
        }
        (r & !LEAF, parent)
    }

    /// Add `item` at `p` (coordinates must not be NaN).
    pub fn insert(&mut self, item: u32, p: &[f64; D]) {
        self.insert_one(item, p);
        if self.len >= 2 * self.built_len + REBUILD_MIN {
            self.rebuild();
        }
    }

    fn insert_one(&mut self, item: u32, p: &[f64; D]) {
        self.len += 1;
        // Descend to the leaf of `p`, growing the boxes on the way.
        let mut r = self.root;
        let mut parent = None;
        while r & LEAF == 0 {
            let s = &mut self.stems[r as usize];
            s.bounds.include(p);
            let right = p[s.dim as usize] >= s.split;
            parent = Some((r as usize, right));
            r = if right { s.right } else { s.left };
        }
        let leaf = r & !LEAF;
        let l = &mut self.leaves[leaf as usize];
        l.bounds.include(p);
        if (l.len as usize) < BUCKET {
            l.items[l.len as usize] = item;
            l.points[l.len as usize] = *p;
            l.len += 1;
            return;
        }
        // Split the full bucket plus the new point on the widest axis.
        let mut pts = [[0.0; D]; BUCKET + 1];
        let mut its = [0u32; BUCKET + 1];
        pts[..BUCKET].copy_from_slice(&l.points);
        its[..BUCKET].copy_from_slice(&l.items);
        pts[BUCKET] = *p;
        its[BUCKET] = item;
        let mut best = (0, 0.0);
        for d in 0..D {
            let (lo, hi) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                    (lo.min(q[d]), hi.max(q[d]))
                });
            if hi - lo > best.1 {
                best = (d, hi - lo);
            }
        }
        if best.1 <= 0.0 {
            // Every point identical: nothing to split on.
            self.overflow.push((item, *p));
            return;
        }
        let dim = best.0;
        let mut vals = [0.0; BUCKET + 1];
        for (v, q) in vals.iter_mut().zip(&pts) {
            *v = q[dim];
        }
        vals.sort_unstable_by(f64::total_cmp);
        let mut split = vals[BUCKET.div_ceil(2)];
        if split <= vals[0] {
            // The median is the minimum: split just above it.
            split = *vals.iter().find(|&&v| v > vals[0]).expect("spread > 0");
        }
        let mut left = Leaf::empty();
        let mut right = Leaf::empty();
        for (q, it) in pts.iter().zip(its) {
            let side = if q[dim] < split {
                &mut left
            } else {
                &mut right
            };
            side.items[side.len as usize] = it;
            side.points[side.len as usize] = *q;
            side.bounds.include(q);
            side.len += 1;
        }
        debug_assert!(left.len > 0 && right.len > 0);
        let bounds = left.bounds.union(&right.bounds);
        self.leaves[leaf as usize] = left;
        let right_index = self.leaves.len() as u32;
        assert!(right_index < LEAF, "k-d index full");
        self.leaves.push(right);
        let stem = self.stems.len() as u32;
        self.stems.push(Stem {
            dim: dim as u32,
            split,
            left: leaf | LEAF,
            right: right_index | LEAF,
            bounds,
        });
        match parent {
            None => self.root = stem,
            Some((s, true)) => self.stems[s].right = stem,
            Some((s, false)) => self.stems[s].left = stem,
        }
    }

    /// Whether a point equal to `p` is stored (one descent and a bucket scan: equal points
    /// always share a bucket or the overflow list).
    pub fn contains(&self, p: &[f64; D]) -> bool {
        let (leaf, _) = self.leaf_of(p);
        let l = &self.leaves[leaf as usize];
        l.points[..l.len as usize].iter().any(|q| q == p)
            || self.overflow.iter().any(|(_, q)| q == p)
    }

    /// Remove `item` stored at `p`; whether it was there.
    pub fn remove(&mut self, item: u32, p: &[f64; D]) -> bool {
        let (leaf, _) = self.leaf_of(p);
        let l = &mut self.leaves[leaf as usize];
        let n = l.len as usize;
        if let Some(k) = l.items[..n].iter().position(|&i| i == item) {
            l.items[k] = l.items[n - 1];
            l.points[k] = l.points[n - 1];
            l.len -= 1;
            self.removed_one();
            return true;
        }
        if let Some(k) = self.overflow.iter().position(|&(i, _)| i == item) {
            self.overflow.swap_remove(k);
            self.removed_one();
            return true;
        }
        false
    }

    fn removed_one(&mut self) {
        self.len -= 1;
        self.removed += 1;
        if self.removed >= self.built_len / 2 + REBUILD_MIN {
            self.rebuild();
        }
    }

    /// Replace the contents with `points` in one balanced build.
    pub fn build_from(&mut self, points: impl IntoIterator<Item = (u32, [f64; D])>) {
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch.clear();
        scratch.extend(points);
        self.build_with(&mut scratch);
        self.scratch = scratch;
    }

    /// Rebuild from the points stored (balanced, tight boxes).
    fn rebuild(&mut self) {
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch.clear();
        scratch.reserve(self.len);
        for l in &self.leaves {
            let n = l.len as usize;
            scratch.extend(
                l.items[..n]
                    .iter()
                    .copied()
                    .zip(l.points[..n].iter().copied()),
            );
        }
        scratch.extend(self.overflow.iter().copied());
        self.build_with(&mut scratch);
        self.scratch = scratch;
    }

    fn build_with(&mut self, points: &mut [(u32, [f64; D])]) {
        self.stems.clear();
        self.leaves.clear();
        self.overflow.clear();
        self.len = points.len();
        self.built_len = points.len();
        self.removed = 0;
        self.root = self.build_node(points);
    }

    /// A subtree holding `points`: a leaf of at most [`BUCKET`], else a stem splitting
    /// on the widest axis at the median (points with `p[dim] < split` left), as
    /// [`Self::insert`] splits a full bucket.
    fn build_node(&mut self, points: &mut [(u32, [f64; D])]) -> u32 {
        let mut bounds = Bounds::empty();
        for (_, p) in points.iter() {
            bounds.include(p);
        }
        let (dim, spread) = (0..D)
            .map(|d| (d, bounds.hi[d] - bounds.lo[d]))
            .fold((0, 0.0), |b, c| if c.1 > b.1 { c } else { b });
        if points.len() <= BUCKET || spread <= 0.0 {
            // Few enough, or every point identical (the rest go to the overflow list).
            let mut leaf = Leaf::empty();
            for (item, p) in points.iter() {
                if (leaf.len as usize) < BUCKET {
                    leaf.items[leaf.len as usize] = *item;
                    leaf.points[leaf.len as usize] = *p;
                    leaf.bounds.include(p);
                    leaf.len += 1;
                } else {
                    self.overflow.push((*item, *p));
                }
            }
            let index = self.leaves.len() as u32;
            assert!(index < LEAF, "k-d index full");
            self.leaves.push(leaf);
            return index | LEAF;
        }
        let mid = points.len() / 2;
        points.select_nth_unstable_by(mid, |a, b| a.1[dim].total_cmp(&b.1[dim]));
        let mut split = points[mid].1[dim];
        if split <= bounds.lo[dim] {
            // The median is the minimum: split just above it.
            split = points
                .iter()
                .map(|(_, p)| p[dim])
                .filter(|&v| v > bounds.lo[dim])
                .fold(f64::INFINITY, f64::min);
        }
        let mut k = 0;
        for j in 0..points.len() {
            if points[j].1[dim] < split {
                points.swap(j, k);
                k += 1;
            }
        }
        let (left, right) = points.split_at_mut(k);
        let left = self.build_node(left);
        let right = self.build_node(right);
        let stem = self.stems.len() as u32;
        self.stems.push(Stem {
            dim: dim as u32,
            split,
            left,
            right,
            bounds,
        });
        stem
    }

    /// The lowest item among the points nearest to `q`, with its squared distance.
    pub fn nearest(&self, q: &[f64; D]) -> Option<(u32, f64)> {
        let mut best = (u32::MAX, f64::INFINITY);
        let root = self.bounds_of(self.root).dist2(q);
        self.nearest_in(self.root, q, root, &mut best);
        for (i, p) in &self.overflow {
            let d = dist2(q, p);
            if d < best.1 || (d == best.1 && *i < best.0) {
                best = (*i, d);
            }
        }
        (best.0 != u32::MAX).then_some(best)
    }

    /// The box of node `r` (a stem or a leaf).
    #[inline]
    fn bounds_of(&self, r: u32) -> &Bounds<D> {
        if r & LEAF != 0 {
            &self.leaves[(r & !LEAF) as usize].bounds
        } else {
            &self.stems[r as usize].bounds
        }
    }

    /// Search below node `r`, whose box lies at squared distance `bound` from `q`: the
    /// child with the nearer box first, and a child only while its box is no farther than
    /// the best so far (ties are visited: the lowest item wins them).
    fn nearest_in(&self, r: u32, q: &[f64; D], bound: f64, best: &mut (u32, f64)) {
        if bound > best.1 {
            return;
        }
        if r & LEAF != 0 {
            let l = &self.leaves[(r & !LEAF) as usize];
            for k in 0..l.len as usize {
                let d = dist2(q, &l.points[k]);
                if d < best.1 || (d == best.1 && l.items[k] < best.0) {
                    *best = (l.items[k], d);
                }
            }
            return;
        }
        let s = &self.stems[r as usize];
        let dl = self.bounds_of(s.left).dist2(q);
        let dr = self.bounds_of(s.right).dist2(q);
        if dl <= dr {
            self.nearest_in(s.left, q, dl, best);
            self.nearest_in(s.right, q, dr, best);
        } else {
            self.nearest_in(s.right, q, dr, best);
            self.nearest_in(s.left, q, dl, best);
        }
    }

    /// Call `f(item, squared distance)` for every point within squared distance `r2` of `q`.
    pub fn within<F: FnMut(u32, f64)>(&self, q: &[f64; D], r2: f64, mut f: F) {
        let mut off = [0.0; D];
        self.within_in(self.root, q, r2, 0.0, &mut off, &mut f);
        for (i, p) in &self.overflow {
            let d = dist2(q, p);
            if d <= r2 {
                f(*i, d);
            }
        }
    }

    /// Call `f(item, point)` for every point inside the closed box [`lo`, `hi`].
    pub fn in_box<F: FnMut(u32, &[f64; D])>(&self, lo: &[f64; D], hi: &[f64; D], mut f: F) {
        self.in_box_in(self.root, lo, hi, &mut f);
        for (i, p) in &self.overflow {
            if inside(p, lo, hi) {
                f(*i, p);
            }
        }
    }

    fn in_box_in<F: FnMut(u32, &[f64; D])>(&self, r: u32, lo: &[f64; D], hi: &[f64; D], f: &mut F) {
        if !self.bounds_of(r).meets(lo, hi) {
            return;
        }
        if r & LEAF != 0 {
            let l = &self.leaves[(r & !LEAF) as usize];
            for k in 0..l.len as usize {
                if inside(&l.points[k], lo, hi) {
                    f(l.items[k], &l.points[k]);
                }
            }
            return;
        }
        let s = &self.stems[r as usize];
        let dim = s.dim as usize;
        if lo[dim] < s.split {
            self.in_box_in(s.left, lo, hi, f);
        }
        if hi[dim] >= s.split {
            self.in_box_in(s.right, lo, hi, f);
        }
    }

    fn within_in<F: FnMut(u32, f64)>(
        &self,
        r: u32,
        q: &[f64; D],
        r2: f64,
        rd: f64,
        off: &mut [f64; D],
        f: &mut F,
    ) {
        if r & LEAF != 0 {
            let l = &self.leaves[(r & !LEAF) as usize];
            if l.bounds.dist2(q) > r2 {
                return;
            }
            for k in 0..l.len as usize {
                let d = dist2(q, &l.points[k]);
                if d <= r2 {
                    f(l.items[k], d);
                }
            }
            return;
        }
        let s = &self.stems[r as usize];
        if s.bounds.dist2(q) > r2 {
            return;
        }
        let dim = s.dim as usize;
        let diff = q[dim] - s.split;
        let (near, far) = if diff >= 0.0 {
            (s.right, s.left)
        } else {
            (s.left, s.right)
        };
        self.within_in(near, q, r2, rd, off, f);
        let old = off[dim];
        let rd_far = rd - old * old + diff * diff;
        if rd_far <= r2 {
            off[dim] = diff.abs();
            self.within_in(far, q, r2, rd_far, off, f);
            off[dim] = old;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn brute_nearest(pts: &[(u32, [f64; 3])], q: &[f64; 3]) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        for (i, p) in pts {
            let d = dist2(q, p);
            if best.is_none_or(|b| d < b.1 || (d == b.1 && *i < b.0)) {
                best = Some((*i, d));
            }
        }
        best
    }

    #[test]
    fn matches_brute_force_with_removals_duplicates_and_grids() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut idx = KdIndex::<3>::with_capacity(8);
        let mut live: Vec<(u32, [f64; 3])> = Vec::new();
        for item in 0..5000u32 {
            let p = match item % 5 {
                0 => [0.0, 0.0, 0.0],
                1 => [
                    f64::from(rng.random_range(0..4)) / 4.0,
                    f64::from(rng.random_range(0..4)),
                    0.5,
                ],
                _ => [rng.random(), rng.random(), rng.random()],
            };
            let dup = live.iter().any(|(_, q)| *q == p);
            assert_eq!(idx.contains(&p), dup);
            idx.insert(item, &p);
            live.push((item, p));
            if item % 3 == 0 && !live.is_empty() {
                let k = rng.random_range(0..live.len());
                let (i, p) = live.swap_remove(k);
                assert!(idx.remove(i, &p));
                assert!(!idx.remove(i, &p));
            }
            if item % 7 == 0 {
                let q = [rng.random(), rng.random::<f64>() * 3.0, rng.random()];
                assert_eq!(idx.nearest(&q), brute_nearest(&live, &q));
                let r2 = 0.05;
                let mut got = Vec::new();
                idx.within(&q, r2, |i, _| got.push(i));
                got.sort_unstable();
                let mut want: Vec<u32> = live
                    .iter()
                    .filter(|(_, p)| dist2(&q, p) <= r2)
                    .map(|(i, _)| *i)
                    .collect();
                want.sort_unstable();
                assert_eq!(got, want);
                // The closed box: points on its faces (the grid) are inside.
                let lo = [q[0] - 0.25, 0.0, q[2] - 0.3];
                let hi = [q[0] + 0.25, 1.0, q[2] + 0.1];
                let mut got = Vec::new();
                idx.in_box(&lo, &hi, |i, p| got.push((i, *p)));
                got.sort_unstable_by_key(|e| e.0);
                let mut want: Vec<(u32, [f64; 3])> = live
                    .iter()
                    .filter(|(_, p)| (0..3).all(|d| p[d] >= lo[d] && p[d] <= hi[d]))
                    .copied()
                    .collect();
                want.sort_unstable_by_key(|e| e.0);
                assert_eq!(got, want);
            }
        }
        assert_eq!(idx.len(), live.len());
        idx.clear();
        assert!(idx.is_empty() && idx.nearest(&[0.0; 3]).is_none());
    }
}
