//! The CPU-built BVH of the compute back-end: a binned-SAH build, flattened depth first, and the
//! CPU twin of the traversal in `shaders/trace_bvh.glsl`.
//!
//! Encoding (see `BvhNode` in common.glsl): an interior node (`count == 0`) has its left child at
//! the next index and its right child at `left_or_first`; a leaf (`count > 0`) holds triangles
//! `[left_or_first, left_or_first + count)` of BVH order. A right child always lies after its
//! parent, so `left_or_first == 0` never names a real child: the empty scene is the single node
//! `count == 0, left_or_first == 0` with an inverted (empty) box, and both traversals test for
//! exactly that before anything else.
//!
//! Depth: the build keeps every root-to-leaf path at most [`MAX_DEPTH`] nodes long (falling back
//! to median splits where SAH would go deeper), so the traversal stack of [`STACK_SIZE`] entries,
//! which holds at most one entry per interior ancestor, never overflows.
//!
//! Ties: the closest hit is the least (t, original triangle index). That rule does not depend on
//! the visiting order, so the BVH and the brute-force twin agree on shared edges too (and the GPU
//! does up to float rounding; see trace_bvh.glsl for its one deliberate difference).
//!
//! Range: the edge functions multiply two coordinates relative to the ray origin, so those must
//! stay well below ~1e19 or the f32 products overflow and the triangle is missed.

use glam::{Vec2, Vec3, Vec3A};

use super::watertight::{self, WatertightRay};
use crate::layout::{BvhNode, GpuTriangle};

/// Longest root-to-leaf path, counted in nodes (a lone root leaf has depth 1).
pub const MAX_DEPTH: usize = 64;
/// Traversal stack entries, `BVH_STACK_SIZE` in trace_bvh.glsl.
pub const STACK_SIZE: usize = 64;
/// The triangle index of a miss (`NO_HIT` in trace_api.glsl).
pub const NO_HIT: u32 = u32::MAX;
/// Most triangles of a leaf the SAH may choose.
pub const MAX_LEAF: usize = 4;
/// Most triangles of a leaf whose centroids all coincide (no plane can separate them).
pub const MAX_LEAF_COINCIDENT: usize = 8;
/// Widens the slab test's far distance to cover the rounding of the near and far distances and
/// of the triangle's t (Ize, "Robust BVH Ray Traversal", JCGT 2013, uses 1 + 2 gamma(3); the GPU's
/// reciprocal is less exact, hence 5 ulps). `BVH_ROBUST` in trace_bvh.glsl.
pub const ROBUST: f32 = 1.0 + 5.0 * f32::EPSILON;

const BINS: usize = 16;
const COST_TRAVERSAL: f32 = 1.0;
const COST_INTERSECT: f32 = 1.0;

/// A closest hit: t in units of the ray's direction, the original triangle index, and the
/// barycentrics (b1, b2) of p1 and p2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub triangle: u32,
    pub bary: Vec2,
}

/// A flattened BVH; `order[k]` is the original index of the k-th triangle in BVH order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    pub nodes: Vec<BvhNode>,
    pub order: Vec<u32>,
}

/// An axis-aligned box; `EMPTY` is inverted so that growing it by anything gives that thing.
/// `Vec3A` (SIMD) because the build spends its time in these unions.
#[derive(Clone, Copy, Debug)]
struct Aabb {
    min: Vec3A,
    max: Vec3A,
}

impl Aabb {
    const EMPTY: Self = Self { min: Vec3A::splat(f32::MAX), max: Vec3A::splat(-f32::MAX) };

    fn union(self, o: Self) -> Self {
        Self { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    fn grow(self, p: Vec3A) -> Self {
        Self { min: self.min.min(p), max: self.max.max(p) }
    }

    /// Half the surface area; 0 for an empty box (which must not reach the SAH as -inf).
    fn half_area(self) -> f32 {
        let d = self.max - self.min;
        if d.min_element() < 0.0 {
            return 0.0;
        }
        d.x * d.y + d.y * d.z + d.z * d.x
    }

    fn extent(self, axis: usize) -> f32 {
        self.max[axis] - self.min[axis]
    }

    fn widest_axis(self) -> usize {
        let d = self.max - self.min;
        if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        }
    }
}

/// A triangle's box and original index: the build partitions these in place, so its passes read
/// memory sequentially instead of chasing indices.
#[derive(Clone, Copy, Debug)]
struct PrimRef {
    bounds: Aabb,
    index: u32,
}

impl PrimRef {
    fn centroid(&self) -> Vec3A {
        (self.bounds.min + self.bounds.max) * 0.5
    }
}

/// Box and centroid box of a range of primitives.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    boxed: Aabb,
    centroids: Aabb,
}

impl Bounds {
    const EMPTY: Self = Self { boxed: Aabb::EMPTY, centroids: Aabb::EMPTY };

    fn of(prims: &[PrimRef]) -> Self {
        prims.iter().fold(Self::EMPTY, |b, p| Self {
            boxed: b.boxed.union(p.bounds),
            centroids: b.centroids.grow(p.centroid()),
        })
    }
}

/// A node still to be built: primitives `[start, end)` at `depth` (root = 1). `parent` is set for
/// a right child, whose index its parent learns only once the left subtree is laid out.
struct Task {
    start: usize,
    end: usize,
    depth: usize,
    bounds: Bounds,
    parent: Option<usize>,
}

/// How a node is split: the first `mid` primitives go left.
struct Split {
    mid: usize,
    left: Bounds,
    right: Bounds,
}

/// Levels a run of median splits needs below a node of `n` primitives until leaves of
/// `MAX_LEAF` or fewer.
fn median_levels(n: usize) -> usize {
    let mut levels = 0;
    let mut m = n;
    while m > MAX_LEAF {
        m = m.div_ceil(2);
        levels += 1;
    }
    levels
}

/// Splits at the middle: by centroid along `axis` if `by_centroid`, else as the primitives lie.
fn median_split(prims: &mut [PrimRef], axis: usize, by_centroid: bool) -> Split {
    let mid = prims.len() / 2;
    if by_centroid {
        prims.select_nth_unstable_by(mid, |a, b| a.centroid()[axis].total_cmp(&b.centroid()[axis]));
    }
    Split { mid, left: Bounds::of(&prims[..mid]), right: Bounds::of(&prims[mid..]) }
}

/// Centroid-to-bin mapping along one axis; the binning and the partition use the same one.
struct Binner {
    axis: usize,
    origin: f32,
    scale: f32,
}

impl Binner {
    fn new(axis: usize, centroids: Aabb) -> Self {
        Self {
            axis,
            origin: centroids.min[axis],
            // Slightly under BINS / extent so that the largest centroid lands in the last bin.
            scale: BINS as f32 * (1.0 - 1e-5) / centroids.extent(axis),
        }
    }

    fn bin(&self, centroid: Vec3A) -> usize {
        // A float-to-int `as` saturates (and maps NaN to 0), so this cannot go out of range.
        (((centroid[self.axis] - self.origin) * self.scale) as usize).min(BINS - 1)
    }
}

/// One axis's bins: the box and primitive count of each.
type Bins = [(Aabb, usize); BINS];

/// The best SAH split of `bins`: (first right bin, cost). Costs are scaled by the node's half
/// area (`node_area`), so a flat or empty box gives no NaN.
fn best_bin_split(bins: &Bins, node_area: f32) -> Option<(usize, f32)> {
    let mut left_area = [0.0f32; BINS];
    let mut left_count = [0usize; BINS];
    let (mut acc, mut count) = (Aabb::EMPTY, 0);
    for i in 0..BINS - 1 {
        acc = acc.union(bins[i].0);
        count += bins[i].1;
        left_area[i] = acc.half_area();
        left_count[i] = count;
    }
    let total = count + bins[BINS - 1].1;
    let mut best: Option<(usize, f32, usize)> = None;
    let (mut acc, mut count) = (Aabb::EMPTY, 0);
    for i in (1..BINS).rev() {
        acc = acc.union(bins[i].0);
        count += bins[i].1;
        let n_left = left_count[i - 1];
        if n_left == 0 || count == 0 {
            continue;
        }
        let cost = COST_TRAVERSAL * node_area
            + COST_INTERSECT * (left_area[i - 1] * n_left as f32 + acc.half_area() * count as f32);
        // On equal cost (flat or point-like boxes) prefer the more balanced split.
        let imbalance = n_left.abs_diff(total - n_left);
        let better = match best {
            None => true,
            Some((_, c, imb)) => cost < c || (cost == c && imbalance < imb),
        };
        if better {
            best = Some((i, cost, imbalance));
        }
    }
    best.map(|(i, cost, _)| (i, cost))
}

/// Moves the primitives of bins below `split_bin` to the front; returns their count and the
/// centroid boxes of both sides (the bins only track the primitives' boxes).
fn partition(prims: &mut [PrimRef], binner: &Binner, split_bin: usize) -> (usize, Aabb, Aabb) {
    let (mut i, mut j) = (0, prims.len());
    let (mut left, mut right) = (Aabb::EMPTY, Aabb::EMPTY);
    // Each primitive is classified once: a swapped-in one is looked at on the next turn.
    while i < j {
        let c = prims[i].centroid();
        if binner.bin(c) < split_bin {
            left = left.grow(c);
            i += 1;
        } else {
            right = right.grow(c);
            j -= 1;
            prims.swap(i, j);
        }
    }
    (i, left, right)
}

/// The cheapest binned SAH split over every axis with a centroid extent:
/// (binner, that axis's bins, first right bin, cost).
fn best_sah_split(prims: &[PrimRef], bounds: &Bounds) -> Option<(Binner, Bins, usize, f32)> {
    let c = bounds.centroids;
    let mut binners: Vec<Binner> = (0..3).filter(|&a| c.extent(a) > 0.0).map(|a| Binner::new(a, c)).collect();
    // One pass bins all axes: the centroid is computed once per primitive.
    let mut all_bins = [[(Aabb::EMPTY, 0usize); BINS]; 3];
    for p in prims {
        let centroid = p.centroid();
        for (binner, bins) in binners.iter().zip(all_bins.iter_mut()) {
            let b = &mut bins[binner.bin(centroid)];
            *b = (b.0.union(p.bounds), b.1 + 1);
        }
    }
    let node_area = bounds.boxed.half_area();
    let (k, split_bin, cost) = (0..binners.len())
        .filter_map(|k| best_bin_split(&all_bins[k], node_area).map(|(i, c)| (k, i, c)))
        .min_by(|a, b| a.2.total_cmp(&b.2))?;
    Some((binners.swap_remove(k), all_bins[k], split_bin, cost))
}

/// Decides how to split the node of `task` (None: make it a leaf), partitioning its primitives.
/// `max_depth` must leave room for median splits below the root (see `build_with_max_depth`).
fn choose_split(prims: &mut [PrimRef], task: &Task, max_depth: usize) -> Option<Split> {
    let n = prims.len();
    if n <= 1 {
        return None;
    }
    let axis = task.bounds.centroids.widest_axis();
    let extent = task.bounds.centroids.extent(axis);
    // A NaN extent (not expected from finite input) also counts as "all centroids coincide".
    if extent.is_nan() || extent <= 0.0 {
        return (n > MAX_LEAF_COINCIDENT).then(|| median_split(prims, axis, false));
    }
    // SAH could peel off one primitive per level; past this point only halving keeps the depth.
    if task.depth + 1 + median_levels(n) > max_depth {
        return (n > MAX_LEAF).then(|| median_split(prims, axis, true));
    }
    let Some((binner, bins, split_bin, cost)) = best_sah_split(prims, &task.bounds) else {
        return Some(median_split(prims, axis, true));
    };
    let node_area = task.bounds.boxed.half_area();
    if n <= MAX_LEAF && COST_INTERSECT * n as f32 * node_area <= cost {
        return None;
    }
    let (mid, left_centroids, right_centroids) = partition(prims, &binner, split_bin);
    if mid == 0 || mid == n {
        // Cannot happen with consistent binning; a median split is the safe answer anyway.
        return Some(median_split(prims, axis, true));
    }
    let side = |r: std::ops::Range<usize>| bins[r].iter().fold(Aabb::EMPTY, |a, b| a.union(b.0));
    Some(Split {
        mid,
        left: Bounds { boxed: side(0..split_bin), centroids: left_centroids },
        right: Bounds { boxed: side(split_bin..BINS), centroids: right_centroids },
    })
}

fn node(bounds: Aabb, left_or_first: u32, count: u32) -> BvhNode {
    BvhNode { bmin: bounds.min.to_array(), left_or_first, bmax: bounds.max.to_array(), count }
}

/// Builds the BVH of `tris` (at most `u32::MAX - 1` of them; coordinates finite).
pub fn build(tris: &[[Vec3; 3]]) -> Bvh {
    build_with_max_depth(tris, MAX_DEPTH)
}

/// [`build`] with a tighter depth cap, clamped to what halving needs (`1 + log2(n / 4)` rounded
/// up) and to [`MAX_DEPTH`]. Where SAH would exceed the cap, nodes are split at the centroid
/// median instead: each such level halves the count, which keeps every path within the cap.
pub fn build_with_max_depth(tris: &[[Vec3; 3]], max_depth: usize) -> Bvh {
    let max_depth = max_depth.min(MAX_DEPTH).max(1 + median_levels(tris.len()));
    if tris.is_empty() {
        return Bvh::empty();
    }
    let mut prims: Vec<PrimRef> = tris
        .iter()
        .enumerate()
        .map(|(i, [a, b, c])| PrimRef {
            bounds: Aabb { min: a.min(*b).min(*c).into(), max: a.max(*b).max(*c).into() },
            index: i as u32,
        })
        .collect();
    let mut nodes: Vec<BvhNode> = Vec::with_capacity(2 * prims.len() - 1);
    // Depth first, left child popped first: it lands right after its parent.
    let mut stack = vec![Task { start: 0, end: prims.len(), depth: 1, bounds: Bounds::of(&prims), parent: None }];
    while let Some(task) = stack.pop() {
        let index = nodes.len();
        if let Some(parent) = task.parent {
            nodes[parent].left_or_first = index as u32;
        }
        let range = &mut prims[task.start..task.end];
        match choose_split(range, &task, max_depth) {
            None => {
                let count = (task.end - task.start) as u32;
                nodes.push(node(task.bounds.boxed, task.start as u32, count));
            }
            Some(split) => {
                nodes.push(node(task.bounds.boxed, 0, 0));
                let mid = task.start + split.mid;
                stack.push(Task {
                    start: mid,
                    end: task.end,
                    depth: task.depth + 1,
                    bounds: split.right,
                    parent: Some(index),
                });
                stack.push(Task {
                    start: task.start,
                    end: mid,
                    depth: task.depth + 1,
                    bounds: split.left,
                    parent: None,
                });
            }
        }
    }
    Bvh { nodes, order: prims.iter().map(|p| p.index).collect() }
}

/// A ray prepared for traversal: the watertight shear plus the slab test's reciprocals.
/// A "flat" axis has a zero (or subnormal) direction component: its reciprocal would be infinite
/// and `0 * inf` a NaN, so its slab is instead all-or-nothing (the origin inside or not).
struct TraversalRay {
    wt: WatertightRay,
    inv: Vec3,
    /// `f32::MAX` on flat axes, where the product is 0 and must not cap the far distance.
    pad: Vec3,
    flat: [bool; 3],
    has_flat: bool,
}

impl TraversalRay {
    fn new(origin: Vec3, dir: Vec3) -> Self {
        let flat = dir.to_array().map(|d| d.is_nan() || d.abs() < f32::MIN_POSITIVE);
        let pick = |i: usize, yes: f32, no: f32| if flat[i] { yes } else { no };
        Self {
            wt: WatertightRay::new(origin, dir),
            inv: Vec3::new(pick(0, 0.0, 1.0 / dir.x), pick(1, 0.0, 1.0 / dir.y), pick(2, 0.0, 1.0 / dir.z)),
            pad: Vec3::new(pick(0, f32::MAX, 0.0), pick(1, f32::MAX, 0.0), pick(2, f32::MAX, 0.0)),
            flat,
            has_flat: flat.contains(&true),
        }
    }

    /// Slab test against `node`'s box clipped to (0, tbest]: the entry distance on a hit.
    fn box_hit(&self, node: &BvhNode, tbest: f32) -> Option<f32> {
        let o = self.wt.origin;
        let (bmin, bmax) = (Vec3::from(node.bmin), Vec3::from(node.bmax));
        let t0 = (bmin - o) * self.inv;
        let t1 = (bmax - o) * self.inv;
        let tlo = t0.min(t1);
        let thi = t0.max(t1) + self.pad;
        let tnear = tlo.x.max(tlo.y).max(tlo.z.max(0.0));
        let tfar = thi.x.min(thi.y).min(thi.z.min(tbest));
        if tnear > tfar * ROBUST {
            return None;
        }
        if self.has_flat {
            let gap = (bmin - o).max(o - bmax);
            if (0..3).any(|i| self.flat[i] && gap[i] > 0.0) {
                return None;
            }
        }
        Some(tnear)
    }
}

impl Bvh {
    /// The empty scene: one interior-looking node whose right child would be itself (see the
    /// module comment).
    pub fn empty() -> Self {
        Self { nodes: vec![node(Aabb::EMPTY, 0, 0)], order: Vec::new() }
    }

    /// True for the empty-scene encoding (or no nodes at all).
    pub fn is_empty(&self) -> bool {
        self.nodes.first().is_none_or(|n| n.count == 0 && n.left_or_first == 0)
    }

    /// The longest root-to-leaf path in nodes (root leaf: 1; empty scene: 1); at most MAX_DEPTH.
    pub fn depth(&self) -> usize {
        if self.is_empty() {
            return self.nodes.len().min(1);
        }
        let mut deepest = 0;
        let mut stack = vec![(0usize, 1usize)];
        while let Some((i, d)) = stack.pop() {
            deepest = deepest.max(d);
            match self.nodes.get(i) {
                Some(n) if n.count == 0 => {
                    stack.push((i + 1, d + 1));
                    stack.push((n.left_or_first as usize, d + 1));
                }
                _ => {}
            }
        }
        deepest
    }

    /// The triangles in BVH order for the GPU, with the original index's bits in `p0[3]`.
    pub fn gpu_triangles(&self, tris: &[[Vec3; 3]]) -> Vec<GpuTriangle> {
        self.gpu_triangles_flagged(tris, &[])
    }

    /// [`Bvh::gpu_triangles`] with each triangle's `TRI_MASKED` flag (from `flags`, by original
    /// index; missing: 0) in p1.w's bits, for the shader's alpha test.
    pub fn gpu_triangles_flagged(&self, tris: &[[Vec3; 3]], flags: &[u32]) -> Vec<GpuTriangle> {
        self.order
            .iter()
            .filter_map(|&i| tris.get(i as usize).map(|t| (i, t)))
            .map(|(i, [p0, p1, p2])| {
                let masked = flags.get(i as usize).copied().unwrap_or(0) & crate::layout::TRI_MASKED;
                GpuTriangle {
                    p0: [p0.x, p0.y, p0.z, f32::from_bits(i)],
                    p1: [p1.x, p1.y, p1.z, f32::from_bits(masked)],
                    p2: [p2.x, p2.y, p2.z, 0.0],
                }
            })
            .collect()
    }

    /// The closest hit with t in (0, tmax); `tris` must be the triangles the BVH was built from.
    pub fn intersect(&self, tris: &[[Vec3; 3]], origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        self.traverse(tris, origin, dir, tmax, false)
    }

    /// Whether any triangle is hit with t in (0, tmax).
    pub fn occluded(&self, tris: &[[Vec3; 3]], origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        self.traverse(tris, origin, dir, tmax, true).is_some()
    }

    /// The traversal of trace_bvh.glsl (`bvh_traverse`), step for step: test both children of an
    /// interior node, go to the nearer, push the farther with its entry distance; on a leaf or a
    /// dead end pop the next entry not beyond the closest hit so far. `any_hit` returns the first.
    fn traverse(&self, tris: &[[Vec3; 3]], origin: Vec3, dir: Vec3, tmax: f32, any_hit: bool) -> Option<Hit> {
        if self.is_empty() {
            return None;
        }
        let ray = TraversalRay::new(origin, dir);
        ray.box_hit(&self.nodes[0], tmax)?;
        let mut best: Option<Hit> = None;
        let mut best_t = tmax;
        let mut stack = [(0u32, 0.0f32); STACK_SIZE];
        let mut sp = 0;
        let mut current = 0usize;
        while let Some(n) = self.nodes.get(current) {
            if n.count == 0 {
                let (l, r) = (current + 1, n.left_or_first as usize);
                let hit_of = |i: usize| self.nodes.get(i).and_then(|c| ray.box_hit(c, best_t));
                match (hit_of(l), hit_of(r)) {
                    (Some(tl), Some(tr)) => {
                        let (near, far, tfar) = if tl <= tr { (l, r, tr) } else { (r, l, tl) };
                        // Built trees never fill the stack (depth <= MAX_DEPTH); the guard only
                        // keeps a hand-made tree from overrunning it, as in the GLSL.
                        if sp < STACK_SIZE {
                            stack[sp] = (far as u32, tfar);
                            sp += 1;
                        }
                        current = near;
                        continue;
                    }
                    (Some(_), None) => {
                        current = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        current = r;
                        continue;
                    }
                    (None, None) => {}
                }
            } else {
                let first = n.left_or_first as usize;
                for k in first..first + n.count as usize {
                    let Some(&index) = self.order.get(k) else {
                        continue;
                    };
                    let Some([p0, p1, p2]) = tris.get(index as usize) else {
                        continue;
                    };
                    let Some((t, b1, b2)) = watertight::intersect(&ray.wt, *p0, *p1, *p2, tmax) else {
                        continue;
                    };
                    let closer = match best {
                        None => true,
                        Some(h) => t < h.t || (t == h.t && index < h.triangle),
                    };
                    if closer {
                        best_t = t;
                        best = Some(Hit { t, triangle: index, bary: Vec2::new(b1, b2) });
                        if any_hit {
                            return best;
                        }
                    }
                }
            }
            // Pop the next subtree that may still hold a closer hit.
            let mut next = None;
            while sp > 0 {
                sp -= 1;
                let (i, t) = stack[sp];
                if t <= best_t * ROBUST {
                    next = Some(i as usize);
                    break;
                }
            }
            match next {
                Some(i) => current = i,
                None => break,
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_tris() -> Vec<[Vec3; 3]> {
        let (a, b) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        let (c, d) = (Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
        vec![[a, b, c], [a, c, d]]
    }

    #[test]
    fn empty_scene_is_one_sentinel_node_and_never_hit() {
        let bvh = build(&[]);
        assert_eq!(bvh.nodes.len(), 1);
        assert_eq!(bvh.nodes[0].count, 0);
        assert_eq!(bvh.nodes[0].left_or_first, 0);
        assert!(bvh.is_empty());
        assert_eq!(bvh.depth(), 1);
        assert!(bvh.intersect(&[], Vec3::ZERO, Vec3::X, f32::MAX).is_none());
        assert!(!bvh.occluded(&[], Vec3::ZERO, Vec3::X, f32::MAX));
        assert!(bvh.gpu_triangles(&[]).is_empty());
    }

    #[test]
    fn single_triangle_is_a_root_leaf() {
        let tris = &quad_tris()[..1];
        let bvh = build(tris);
        assert_eq!(bvh.nodes.len(), 1);
        assert_eq!((bvh.nodes[0].left_or_first, bvh.nodes[0].count), (0, 1));
        assert!(!bvh.is_empty());
        let h = bvh.intersect(tris, Vec3::new(0.7, 0.2, 1.0), Vec3::NEG_Z, 10.0).expect("hit");
        assert_eq!(h.triangle, 0);
        assert!((h.t - 1.0).abs() < 1e-6);
    }

    #[test]
    fn gpu_triangles_carry_original_index_bits() {
        let mut tris = quad_tris();
        tris.extend(quad_tris().iter().map(|t| t.map(|p| p + Vec3::X * 5.0)));
        let bvh = build(&tris);
        let gpu = bvh.gpu_triangles(&tris);
        assert_eq!(gpu.len(), tris.len());
        for (k, g) in gpu.iter().enumerate() {
            let i = g.p0[3].to_bits();
            assert_eq!(i, bvh.order[k]);
            assert_eq!(g.p1[3], 0.0);
            assert_eq!(&g.p2[..3], &tris[i as usize][2].to_array()[..]);
        }
    }

    #[test]
    fn flat_axis_ray_on_box_face_hits() {
        // The ray runs in the plane x = 1 (the boxes' max face) with dir.x == 0.
        let tris = quad_tris();
        let bvh = build(&tris);
        let h = bvh.intersect(&tris, Vec3::new(1.0, 0.5, 1.0), Vec3::NEG_Z, 10.0);
        assert_eq!(h, watertight::brute_force(&tris, Vec3::new(1.0, 0.5, 1.0), Vec3::NEG_Z, 10.0));
        assert!(h.is_some());
        // Just outside the face on the flat axis: a miss, not a NaN-driven hit.
        let o = Vec3::new(1.0 + 1e-6, 0.5, 1.0);
        assert!(bvh.intersect(&tris, o, Vec3::NEG_Z, 10.0).is_none());
    }

    #[test]
    fn flat_axis_slab_is_all_or_nothing() {
        let n = node(Aabb { min: Vec3A::ZERO, max: Vec3A::ONE }, 0, 1);
        let inside = TraversalRay::new(Vec3::new(1.0, 0.5, -2.0), Vec3::Z);
        assert_eq!(inside.box_hit(&n, f32::MAX), Some(2.0));
        let outside = TraversalRay::new(Vec3::new(1.5, 0.5, -2.0), Vec3::Z);
        assert_eq!(outside.box_hit(&n, f32::MAX), None);
        // Beyond the closest hit so far: culled.
        assert_eq!(inside.box_hit(&n, 1.0), None);
    }

    #[test]
    fn median_levels_counts_halvings() {
        assert_eq!(median_levels(1), 0);
        assert_eq!(median_levels(4), 0);
        assert_eq!(median_levels(5), 1);
        assert_eq!(median_levels(8), 1);
        assert_eq!(median_levels(9), 2);
    }

    #[test]
    fn exponential_chain_respects_the_depth_cap() {
        // Centroids at 1.1^i: SAH would peel one triangle per level.
        let tris: Vec<[Vec3; 3]> = (0..600)
            .map(|i| {
                let x = 1.1f32.powi(i);
                let s = x * 0.01;
                [Vec3::new(x, 0.0, 0.0), Vec3::new(x + s, 0.0, 0.0), Vec3::new(x, s, s)]
            })
            .collect();
        let bvh = build(&tris);
        assert!(bvh.depth() <= MAX_DEPTH, "depth {}", bvh.depth());
        let mut seen = bvh.order.clone();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(k, &i)| k as u32 == i));
    }
}
