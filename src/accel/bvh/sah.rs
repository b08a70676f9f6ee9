//! The SAH build: the [`Bvh`] of a triangle list, laid out depth first, with median splits
//! wherever SAH would take a path past the depth cap. Nodes of more than `SWEEP_MAX` primitives
//! split at the best of 16 bins an axis, smaller ones at the best plane between their sorted
//! centroids (`sweep.rs`). Large subtrees build their two children on separate cores (rayon);
//! the tree is the same as on one thread (1.7-1.8x on 2 cores at 1M triangles,
//! docs/performance/backends.md).

use glam::{Vec3, Vec3A};
use rayon::prelude::*;

use super::chunks::Chunks;
use super::sweep::{self, SWEEP_MAX};
use super::{node, Bvh, BvhNode, MAX_DEPTH, MAX_LEAF, MAX_LEAF_COINCIDENT};

const BINS: usize = 16;
pub(super) const COST_TRAVERSAL: f32 = 1.0;
pub(super) const COST_INTERSECT: f32 = 1.0;

/// An axis-aligned box; `EMPTY` is inverted so that growing it by anything gives that thing.
/// `Vec3A` (SIMD) because the build spends its time in these unions.
#[derive(Clone, Copy, Debug)]
pub(super) struct Aabb {
    pub(super) min: Vec3A,
    pub(super) max: Vec3A,
}

impl Aabb {
    pub(super) const EMPTY: Self = Self { min: Vec3A::splat(f32::MAX), max: Vec3A::splat(-f32::MAX) };

    pub(super) fn union(self, o: Self) -> Self {
        Self { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    fn grow(self, p: Vec3A) -> Self {
        Self { min: self.min.min(p), max: self.max.max(p) }
    }

    /// Half the surface area; 0 for an empty box (which must not reach the SAH as -inf).
    pub(super) fn half_area(self) -> f32 {
        let d = self.max - self.min;
        if d.min_element() < 0.0 {
            return 0.0;
        }
        d.x * d.y + d.y * d.z + d.z * d.x
    }

    pub(super) fn extent(self, axis: usize) -> f32 {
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
pub(super) struct PrimRef {
    pub(super) bounds: Aabb,
    pub(super) index: u32,
}

impl PrimRef {
    pub(super) fn centroid(&self) -> Vec3A {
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
    pub(super) const EMPTY: Self = Self { boxed: Aabb::EMPTY, centroids: Aabb::EMPTY };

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

impl Split {
    /// The first `mid` of `prims` left, each side's bounds folded from its primitives.
    fn at(prims: &[PrimRef], mid: usize) -> Self {
        Split { mid, left: Bounds::of(&prims[..mid]), right: Bounds::of(&prims[mid..]) }
    }
}

/// Levels a run of median splits needs below a node of `n` primitives until leaves of
/// `MAX_LEAF` or fewer.
pub(super) fn median_levels(n: usize) -> usize {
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
    Split::at(prims, mid)
}

/// Centroid-to-bin mapping on all three axes at once (an axis whose centroids coincide maps
/// everything to bin 0 and is never chosen); the binning and the partition use the same one.
struct Binner {
    origin: Vec3A,
    scale: Vec3A,
}

impl Binner {
    fn new(centroids: Aabb) -> Self {
        let extent = centroids.max - centroids.min;
        // Slightly under BINS / extent so that the largest centroid lands in the last bin (the
        // clamp in `bins` would put it there too; the factor keeps the bins the tree had).
        Self { origin: centroids.min, scale: Vec3A::splat(BINS as f32 * (1.0 - 1e-5)) / extent }
    }

    /// The centroid's bin on each axis, clamped to the bins. A flat axis's 0 * inf is NaN: `max`
    /// returns its second operand (0) on SSE2 and in glam's scalar code, and where it keeps the
    /// NaN (NEON) the cast maps it to 0, so such an axis puts everything in bin 0.
    fn bins(&self, centroid: Vec3A) -> [usize; 3] {
        let f = ((centroid - self.origin) * self.scale).max(Vec3A::ZERO).min(Vec3A::splat((BINS - 1) as f32));
        // Through i32: a float-to-u64 cast needs a branch on x86-64, one to i32 does not.
        [f.x as i32 as usize, f.y as i32 as usize, f.z as i32 as usize]
    }

    fn bin(&self, axis: usize, centroid: Vec3A) -> usize {
        self.bins(centroid)[axis]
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
fn partition(prims: &mut [PrimRef], binner: &Binner, axis: usize, split_bin: usize) -> (usize, Aabb, Aabb) {
    let (mut i, mut j) = (0, prims.len());
    let (mut left, mut right) = (Aabb::EMPTY, Aabb::EMPTY);
    // Each primitive is classified once: a swapped-in one is looked at on the next turn.
    while i < j {
        let c = prims[i].centroid();
        if binner.bin(axis, c) < split_bin {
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

/// Every axis's bins of a node.
type AxisBins = [Bins; 3];
const NO_BINS: AxisBins = [[(Aabb::EMPTY, 0); BINS]; 3];

/// Nodes of at least this many primitives are binned in chunks of `BIN_CHUNK` on every core
/// and the bins merged: the top of the tree is split one node at a time, so its nodes would
/// otherwise leave all cores but one idle (most of them on a many-core host). Unions and counts
/// merge exactly in any order, so the bins, and the tree, are those of one pass.
const PARALLEL_BIN_MIN: usize = 64 * 1024;
const BIN_CHUNK: usize = 16 * 1024;

/// The bins of `prims` on all three axes.
fn bin(prims: &[PrimRef], binner: &Binner) -> AxisBins {
    let mut all_bins = NO_BINS;
    // One pass bins all axes: the centroid is computed once per primitive.
    for p in prims {
        for (bins, b) in all_bins.iter_mut().zip(binner.bins(p.centroid())) {
            let bin = &mut bins[b];
            *bin = (bin.0.union(p.bounds), bin.1 + 1);
        }
    }
    all_bins
}

fn merge(mut a: AxisBins, b: AxisBins) -> AxisBins {
    for (x, y) in a.iter_mut().flatten().zip(b.iter().flatten()) {
        *x = (x.0.union(y.0), x.1 + y.1);
    }
    a
}

/// The cheapest binned SAH split over every axis with a centroid extent:
/// (binner, axis, that axis's bins, first right bin, cost).
fn best_sah_split(prims: &[PrimRef], bounds: &Bounds) -> Option<(Binner, usize, Bins, usize, f32)> {
    let c = bounds.centroids;
    let binner = Binner::new(c);
    let all_bins = if prims.len() >= PARALLEL_BIN_MIN {
        prims.par_chunks(BIN_CHUNK).map(|chunk| bin(chunk, &binner)).reduce(|| NO_BINS, merge)
    } else {
        bin(prims, &binner)
    };
    let node_area = bounds.boxed.half_area();
    let (axis, split_bin, cost) = (0..3)
        .filter(|&a| c.extent(a) > 0.0)
        .filter_map(|a| best_bin_split(&all_bins[a], node_area).map(|(i, c)| (a, i, c)))
        .min_by(|a, b| a.2.total_cmp(&b.2))?;
    Some((binner, axis, all_bins[axis], split_bin, cost))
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
    if n <= SWEEP_MAX {
        return sweep_split(prims, &task.bounds);
    }
    let Some((binner, split_axis, bins, split_bin, _)) = best_sah_split(prims, &task.bounds) else {
        return Some(median_split(prims, axis, true));
    };
    // n > SWEEP_MAX >= MAX_LEAF here: no leaf to weigh (the rule lives in `sweep_split`).
    let (mid, left_centroids, right_centroids) = partition(prims, &binner, split_axis, split_bin);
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

/// [`choose_split`] of a small node, by a sweep (`sweep.rs`).
fn sweep_split(prims: &mut [PrimRef], bounds: &Bounds) -> Option<Split> {
    let node_area = bounds.boxed.half_area();
    let Some(best) = sweep::best_sweep(prims, bounds.centroids, node_area) else {
        return Some(median_split(prims, bounds.centroids.widest_axis(), true));
    };
    if prims.len() <= MAX_LEAF && COST_INTERSECT * prims.len() as f32 * node_area <= best.cost {
        return None;
    }
    sweep::apply(prims, &best);
    Some(Split::at(prims, best.mid))
}

/// Builds the BVH of `tris` (at most `u32::MAX - 1` of them; coordinates finite).
pub fn build(tris: &[[Vec3; 3]]) -> Bvh {
    build_with_max_depth(tris, MAX_DEPTH)
}

/// Subtrees of at least this many primitives split on one thread and build their two children
/// in parallel (`rayon::join`); below it a split's work is too small to be worth sharing, and the
/// subtree is built by one thread. The tree does not depend on it: every split sees the same
/// primitives in the same order as on one thread.
const PARALLEL_MIN: usize = 16 * 1024;

/// [`build`] with a tighter depth cap, clamped to what halving needs (`1 + log2(n / 4)` rounded
/// up) and to [`MAX_DEPTH`]. Where SAH would exceed the cap, nodes are split at the centroid
/// median instead: each such level halves the count, which keeps every path within the cap.
pub fn build_with_max_depth(tris: &[[Vec3; 3]], max_depth: usize) -> Bvh {
    build_with_limits(tris, max_depth, PARALLEL_MIN)
}

/// [`build_with_max_depth`], splitting subtrees of `parallel_min` or more primitives in parallel
/// (the tests build the same tree with every threshold).
pub(super) fn build_with_limits(tris: &[[Vec3; 3]], max_depth: usize, parallel_min: usize) -> Bvh {
    let max_depth = max_depth.min(MAX_DEPTH).max(1 + median_levels(tris.len()));
    if tris.is_empty() {
        return Bvh::empty();
    }
    let mut prims: Vec<PrimRef> = tris
        .par_iter()
        .enumerate()
        .map(|(i, [a, b, c])| PrimRef {
            bounds: Aabb { min: a.min(*b).min(*c).into(), max: a.max(*b).max(*c).into() },
            index: i as u32,
        })
        .collect();
    let bounds = Bounds::of(&prims);
    let root = Task { start: 0, end: tris.len(), depth: 1, bounds, parent: None };
    let nodes = subtree(&mut prims, 0, root, &Limits { max_depth, parallel_min }).flatten(relocate);
    Bvh { nodes, order: prims.iter().map(|p| p.index).collect() }
}

/// What bounds a build: the depth cap and the size from which subtrees are split in parallel.
struct Limits {
    max_depth: usize,
    parallel_min: usize,
}

/// The nodes of the subtree over `prims` (which begin at `offset` in BVH order), depth first with
/// its root at 0: interior nodes name their right child by its index relative to their part, which
/// `Chunks::flatten(relocate)` turns into the index in the whole list.
fn subtree(prims: &mut [PrimRef], offset: usize, task: Task, limits: &Limits) -> Chunks<BvhNode> {
    if prims.len() < limits.parallel_min.max(2) {
        return Chunks::new(sequential(prims, offset, task, limits.max_depth));
    }
    let Some(split) = choose_split(prims, &task, limits.max_depth) else {
        return Chunks::new(vec![node(task.bounds.boxed, offset as u32, prims.len() as u32)]);
    };
    let (l, r) = prims.split_at_mut(split.mid);
    let child = |bounds| Task { start: 0, end: 0, depth: task.depth + 1, bounds, parent: None };
    let (left, right) = rayon::join(
        || subtree(l, offset, Task { end: split.mid, ..child(split.left) }, limits),
        || subtree(r, offset + split.mid, Task { end: r.len(), ..child(split.right) }, limits),
    );
    let mut nodes = Chunks::new(vec![node(task.bounds.boxed, (1 + left.len()) as u32, 0)]);
    nodes.append(left);
    nodes.append(right);
    nodes
}

/// Moves an interior node's right-child index by `shift` (`Chunks::flatten`).
fn relocate(n: &mut BvhNode, shift: u32) {
    if n.count == 0 {
        n.left_or_first += shift;
    }
}

/// [`subtree`] on one thread, with an explicit stack: the left child is popped first, so it lands
/// right after its parent.
fn sequential(prims: &mut [PrimRef], offset: usize, root: Task, max_depth: usize) -> Vec<BvhNode> {
    let mut nodes: Vec<BvhNode> = Vec::with_capacity(2 * prims.len() - 1);
    let mut stack = vec![root];
    while let Some(task) = stack.pop() {
        let index = nodes.len();
        if let Some(parent) = task.parent {
            nodes[parent].left_or_first = index as u32;
        }
        let range = &mut prims[task.start..task.end];
        match choose_split(range, &task, max_depth) {
            None => {
                let count = (task.end - task.start) as u32;
                nodes.push(node(task.bounds.boxed, (offset + task.start) as u32, count));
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
    nodes
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bins merged from chunks are the bins of one pass, which is what lets large nodes bin on
    /// every core without changing the tree.
    #[test]
    fn merged_chunk_bins_are_one_pass_bins() {
        let mut u = crate::accel::bvh::uniform(3);
        let prims: Vec<PrimRef> = (0..1000)
            .map(|i| {
                let lo = Vec3A::new(u(), u(), u()) * 50.0;
                PrimRef { bounds: Aabb { min: lo, max: lo + Vec3A::new(u(), u(), u()) }, index: i }
            })
            .collect();
        let binner = Binner::new(Bounds::of(&prims).centroids);
        let flat =
            |b: AxisBins| b.iter().flatten().map(|(a, n)| (a.min.to_array(), a.max.to_array(), *n)).collect::<Vec<_>>();
        let one = flat(bin(&prims, &binner));
        for chunk in [1, 37, 999] {
            let merged = prims.chunks(chunk).map(|c| bin(c, &binner)).fold(NO_BINS, merge);
            assert_eq!(flat(merged), one, "chunks of {chunk}");
        }
        assert_eq!(one.iter().map(|b| b.2).sum::<usize>(), 3 * prims.len());
    }
}
