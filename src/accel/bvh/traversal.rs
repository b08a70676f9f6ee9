//! Closest-hit and any-hit queries of the binary [`Bvh`] (the shader traverses its 4-wide
//! collapse, `wide.rs`), and what both traversals share: the prepared ray and the leaf test.

use glam::{Vec2, Vec3};

use super::BvhNode;
use super::{Bvh, Hit, ROBUST, STACK_SIZE};
use crate::accel::watertight::{self, WatertightRay};

/// A ray prepared for traversal: the watertight shear plus the slab test's reciprocals.
/// A "flat" axis has a zero (or subnormal) direction component: its reciprocal would be infinite
/// and `0 * inf` a NaN, so its slab is instead all-or-nothing (the origin inside or not).
pub(super) struct TraversalRay {
    wt: WatertightRay,
    inv: Vec3,
    /// `f32::MAX` on flat axes, where the product is 0 and must not cap the far distance.
    pad: Vec3,
    flat: [bool; 3],
    has_flat: bool,
}

impl TraversalRay {
    pub(super) fn new(origin: Vec3, dir: Vec3) -> Self {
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
    pub(super) fn box_hit(&self, node: &BvhNode, tbest: f32) -> Option<f32> {
        self.slab(Vec3::from(node.bmin), Vec3::from(node.bmax), tbest)
    }

    /// Slab test against the box (bmin, bmax) clipped to (0, tbest] (`bvh_children` in
    /// trace_bvh.glsl does four at once, for a wide node): the entry distance on a hit.
    pub(super) fn slab(&self, bmin: Vec3, bmax: Vec3, tbest: f32) -> Option<f32> {
        let o = self.wt.origin;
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

/// Pops the stack's entries (word, entry distance) until one may still hold a hit closer than
/// `best_t`, and returns its word; None once the stack is empty.
pub(super) fn pop_closer(stack: &[(u32, f32)], sp: &mut usize, best_t: f32) -> Option<u32> {
    while *sp > 0 {
        *sp -= 1;
        let (word, t) = stack[*sp];
        if t <= best_t * ROBUST {
            return Some(word);
        }
    }
    None
}

/// The closest hit so far and its t (tmax before the first).
pub(super) struct Best {
    pub(super) hit: Option<Hit>,
    pub(super) t: f32,
}

/// Tests the triangles `range` of BVH order (original indices in `order`) against the ray and
/// keeps the closest, by (t, original index) so that the visiting order does not matter. True
/// when `any_hit` and a hit was found: the caller returns at once.
#[allow(clippy::too_many_arguments)]
pub(super) fn test_leaf(
    order: &[u32],
    tris: &[[Vec3; 3]],
    ray: &TraversalRay,
    range: std::ops::Range<usize>,
    tmax: f32,
    any_hit: bool,
    best: &mut Best,
    visits: &mut Visits,
) -> bool {
    for k in range {
        visits.triangles += 1;
        let Some(&index) = order.get(k) else {
            continue;
        };
        let Some([p0, p1, p2]) = tris.get(index as usize) else {
            continue;
        };
        let Some((t, b1, b2)) = watertight::intersect(&ray.wt, *p0, *p1, *p2, tmax) else {
            continue;
        };
        let closer = match best.hit {
            None => true,
            Some(h) => t < h.t || (t == h.t && index < h.triangle),
        };
        if closer {
            best.t = t;
            best.hit = Some(Hit { t, triangle: index, bary: Vec2::new(b1, b2) });
            if any_hit {
                return true;
            }
        }
    }
    false
}

/// What a traversal did: a node visit per node fetched and a triangle test per leaf triangle.
/// The wide traversal counts as trace_bvh.glsl does with COUNT_TRAVERSAL, a visit per wide node
/// (leaves are child words, never fetched as nodes); the binary one a visit per node, interior or
/// leaf, the root included. So a binary count includes its leaves and a wide one does not.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Visits {
    pub nodes: u64,
    pub triangles: u64,
}

/// The ray queries both trees answer, each from its one traversal.
pub trait Traverse {
    /// The closest hit with t in (0, tmax) (with `any_hit`, the first found), adding what the
    /// traversal did to `visits`; `tris` must be the triangles the tree was built from.
    fn traverse(
        &self,
        tris: &[[Vec3; 3]],
        origin: Vec3,
        dir: Vec3,
        tmax: f32,
        any_hit: bool,
        visits: &mut Visits,
    ) -> Option<Hit>;

    /// The closest hit with t in (0, tmax).
    fn intersect(&self, tris: &[[Vec3; 3]], origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        self.traverse(tris, origin, dir, tmax, false, &mut Visits::default())
    }

    /// [`Traverse::intersect`], adding what the traversal did to `visits`.
    fn intersect_counting(
        &self,
        tris: &[[Vec3; 3]],
        origin: Vec3,
        dir: Vec3,
        tmax: f32,
        visits: &mut Visits,
    ) -> Option<Hit> {
        self.traverse(tris, origin, dir, tmax, false, visits)
    }

    /// Whether any triangle is hit with t in (0, tmax).
    fn occluded(&self, tris: &[[Vec3; 3]], origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        self.traverse(tris, origin, dir, tmax, true, &mut Visits::default()).is_some()
    }
}

impl Traverse for Bvh {
    /// The binary traversal: test both children of an interior node, go to the nearer, push the
    /// farther with its entry distance; on a leaf or a dead end pop the next entry not beyond the
    /// closest hit so far.
    fn traverse(
        &self,
        tris: &[[Vec3; 3]],
        origin: Vec3,
        dir: Vec3,
        tmax: f32,
        any_hit: bool,
        visits: &mut Visits,
    ) -> Option<Hit> {
        if self.is_empty() {
            return None;
        }
        let ray = TraversalRay::new(origin, dir);
        ray.box_hit(&self.nodes[0], tmax)?;
        let mut best = Best { hit: None, t: tmax };
        let mut stack = [(0u32, 0.0f32); STACK_SIZE];
        let mut sp = 0;
        let mut current = 0usize;
        while let Some(n) = self.nodes.get(current) {
            visits.nodes += 1;
            if n.count == 0 {
                let (l, r) = (current + 1, n.left_or_first as usize);
                let hit_of = |i: usize| self.nodes.get(i).and_then(|c| ray.box_hit(c, best.t));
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
                if test_leaf(&self.order, tris, &ray, first..first + n.count as usize, tmax, any_hit, &mut best, visits)
                {
                    return best.hit;
                }
            }
            match pop_closer(&stack, &mut sp, best.t) {
                Some(i) => current = i as usize,
                None => break,
            }
        }
        best.hit
    }
}
