//! The exact SAH split of a small node: every plane between its centroids sorted on each axis
//! (a sweep). Binning costs the same 16 bins an axis for 3 primitives as for 3 000, and most nodes
//! of a tree are small; a sweep costs O(n log n) and finds the best split, not the best binned one.

use super::sah::{Aabb, PrimRef, COST_INTERSECT, COST_TRAVERSAL};

/// Nodes of at most this many primitives are split by a sweep, larger ones by binning.
pub(super) const SWEEP_MAX: usize = 16;
// The leaf rule (at most MAX_LEAF primitives) is weighed only on swept nodes.
const _: () = assert!(SWEEP_MAX >= super::MAX_LEAF);

/// A node's best sweep split: the first `mid` primitives of `order` go left.
pub(super) struct Sweep {
    pub(super) order: [u8; SWEEP_MAX],
    pub(super) mid: usize,
    pub(super) cost: f32,
}

/// The cheapest split of `prims` (2..=SWEEP_MAX of them) over every axis on which their
/// centroids differ; costs scaled as the binned split's. On equal cost the more balanced split
/// wins, then the lower axis: the result depends on the primitives' order only through ties of
/// equal centroids, which sort by position.
pub(super) fn best_sweep(prims: &[PrimRef], centroids: Aabb, node_area: f32) -> Option<Sweep> {
    let n = prims.len();
    debug_assert!((2..=SWEEP_MAX).contains(&n));
    let mut best: Option<(Sweep, usize)> = None;
    for axis in (0..3).filter(|&a| centroids.extent(a) > 0.0) {
        // (centroid, position) pairs: the sort compares stored keys, not recomputed centroids.
        let mut keyed = [(0.0f32, 0u8); SWEEP_MAX];
        for (k, (slot, p)) in keyed.iter_mut().zip(prims).enumerate() {
            *slot = (p.centroid()[axis], k as u8);
        }
        keyed[..n].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let order: [u8; SWEEP_MAX] = std::array::from_fn(|k| keyed[k].1);
        // right_area[k]: the box of the primitives from sorted position k on.
        let mut right_area = [0.0f32; SWEEP_MAX];
        let mut acc = Aabb::EMPTY;
        for k in (1..n).rev() {
            acc = acc.union(prims[order[k] as usize].bounds);
            right_area[k] = acc.half_area();
        }
        let mut acc = Aabb::EMPTY;
        for mid in 1..n {
            acc = acc.union(prims[order[mid - 1] as usize].bounds);
            let cost = COST_TRAVERSAL * node_area
                + COST_INTERSECT * (acc.half_area() * mid as f32 + right_area[mid] * (n - mid) as f32);
            let imbalance = mid.abs_diff(n - mid);
            let better = match &best {
                None => true,
                Some((b, imb)) => cost < b.cost || (cost == b.cost && imbalance < *imb),
            };
            if better {
                best = Some((Sweep { order, mid, cost }, imbalance));
            }
        }
    }
    best.map(|(s, _)| s)
}

/// Puts `prims` in the sweep's order (its left side first).
pub(super) fn apply(prims: &mut [PrimRef], sweep: &Sweep) {
    let mut sorted = [prims[0]; SWEEP_MAX];
    for (slot, &k) in sorted.iter_mut().zip(&sweep.order[..prims.len()]) {
        *slot = prims[k as usize];
    }
    prims.copy_from_slice(&sorted[..prims.len()]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    /// Small nodes of random boxes, flat on one axis (every centroid's y equal), and in coincident
    /// pairs (ties between equal centroids and equal costs).
    fn cases() -> Vec<Vec<PrimRef>> {
        let mut u = crate::accel::bvh::uniform(5);
        let mut cases = Vec::new();
        for n in 2..=SWEEP_MAX {
            let boxes: Vec<(Vec3A, Vec3A)> =
                (0..n).map(|_| (Vec3A::new(u(), u(), u()) * 10.0, Vec3A::new(u(), u(), u()))).collect();
            let flat: Vec<(Vec3A, Vec3A)> =
                boxes.iter().map(|&(lo, d)| (lo * Vec3A::new(1.0, 0.0, 1.0), d * Vec3A::new(1.0, 0.0, 1.0))).collect();
            let pairs: Vec<(Vec3A, Vec3A)> = (0..n).map(|i| boxes[i / 2]).collect();
            for set in [boxes, flat, pairs] {
                let prims = set.iter().enumerate();
                cases.push(
                    prims
                        .map(|(i, &(lo, d))| PrimRef { bounds: Aabb { min: lo, max: lo + d }, index: i as u32 })
                        .collect(),
                );
            }
        }
        cases
    }

    fn fold(prims: &[PrimRef]) -> Aabb {
        prims.iter().fold(Aabb::EMPTY, |a, p| a.union(p.bounds))
    }

    /// The cost of putting the first `mid` of `prims` left, each side's box folded afresh.
    fn split_cost(prims: &[PrimRef], mid: usize) -> f32 {
        let (l, r, n) = (fold(&prims[..mid]), fold(&prims[mid..]), prims.len());
        fold(prims).half_area() + l.half_area() * mid as f32 + r.half_area() * (n - mid) as f32
    }

    /// The sweep's split costs what the best of every (axis, count) split by sorted centroid
    /// costs, and `apply` puts exactly that split's primitives left, each once. (The boxes are
    /// unions, which are exact, so the costs differ by the order of three additions at most.)
    #[test]
    fn sweep_finds_the_cheapest_sorted_split() {
        for prims in cases() {
            let n = prims.len();
            let centroids = prims
                .iter()
                .fold(Aabb::EMPTY, |a, p| Aabb { min: a.min.min(p.centroid()), max: a.max.max(p.centroid()) });
            let best = best_sweep(&prims, centroids, fold(&prims).half_area());
            // Two coincident boxes: no plane separates them (`choose_split` never asks).
            let Some(best) = best else {
                assert!((0..3).all(|a| centroids.extent(a) == 0.0), "n {n}: no split found");
                continue;
            };
            let mut cheapest = f32::INFINITY;
            for axis in 0..3 {
                let mut sorted = prims.clone();
                sorted.sort_by(|a, b| a.centroid()[axis].total_cmp(&b.centroid()[axis]));
                cheapest = (1..n).map(|mid| split_cost(&sorted, mid)).fold(cheapest, f32::min);
            }
            assert!((best.cost - cheapest).abs() <= 1e-6 * cheapest, "n {n}: {} against {cheapest}", best.cost);
            let mut applied = prims.clone();
            apply(&mut applied, &best);
            let cost = split_cost(&applied, best.mid);
            assert!((cost - best.cost).abs() <= 1e-6 * cost, "n {n}: the applied split costs {cost}");
            let mut seen: Vec<u32> = applied.iter().map(|p| p.index).collect();
            seen.sort_unstable();
            assert!(seen.iter().enumerate().all(|(k, &i)| i == k as u32), "n {n}: not a permutation");
        }
    }
}
