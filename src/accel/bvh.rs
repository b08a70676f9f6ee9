//! The CPU-built BVH of the compute back-end: an SAH build (binned, and swept on small nodes),
//! flattened depth first, and the CPU twin of the traversal in `shaders/trace_bvh.glsl`.
//!
//! The build is `sah`, the traversal twin `traversal`; this file holds what both share: the
//! flattened node layout the GPU reads and its triangles in BVH order.
//!
//! The GPU does not read this tree: it traverses its 4-wide, compressed collapse (`wide`,
//! `quantize`), whose leaves keep this tree's triangle order.
//!
//! Encoding ([`BvhNode`]): an interior node (`count == 0`) has its left child at
//! the next index and its right child at `left_or_first`; a leaf (`count > 0`) holds triangles
//! `[left_or_first, left_or_first + count)` of BVH order. A right child always lies after its
//! parent, so `left_or_first == 0` never names a real child: the empty scene is the single node
//! `count == 0, left_or_first == 0` with an inverted (empty) box, and the binary traversal tests
//! for exactly that before anything else (the wide tree encodes it as a root of empty slots).
//!
//! Depth: the build keeps every root-to-leaf path at most [`MAX_DEPTH`] nodes long (falling back
//! to median splits where SAH would go deeper), so the binary traversal's stack of [`STACK_SIZE`]
//! entries, which holds at most one entry per interior ancestor, never overflows (the wide
//! traversal's bound: `wide::STACK_SIZE`).
//!
//! Ties: the closest hit is the least (t, original triangle index). That rule does not depend on
//! the visiting order, so the BVH and the brute-force twin agree on shared edges too (and the GPU
//! does up to float rounding; see trace_bvh.glsl for its one deliberate difference).
//!
//! Range: the edge functions multiply two coordinates relative to the ray origin, so those must
//! stay well below ~1e19 or the f32 products overflow and the triangle is missed.

mod chunks;
mod quantize;
mod sah;
mod sweep;
mod traversal;
mod wide;

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::layout::GpuTriangle;
use sah::Aabb;

/// The tests' uniform numbers in [0, 1): a linear congruential generator from `seed` (the
/// Numerical Recipes constants), the same sequence on every machine.
#[cfg(test)]
fn uniform(seed: u32) -> impl FnMut() -> f32 {
    let mut s = seed;
    move || {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) as f32 / (1 << 24) as f32
    }
}

pub use sah::{build, build_with_max_depth};
pub use traversal::{Traverse, Visits};
pub use wide::{WideBvh, WIDTH};

/// Longest root-to-leaf path, counted in nodes (a lone root leaf has depth 1).
pub const MAX_DEPTH: usize = 64;
/// The binary traversal's stack entries (the shader's wide traversal has `wide::STACK_SIZE`).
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

/// A node of the binary tree, depth first (encoding in the module comment).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhNode {
    pub bmin: [f32; 3],
    pub left_or_first: u32,
    pub bmax: [f32; 3],
    pub count: u32,
}

/// Half the surface area of the box (lo, hi) in f64, 0 for an empty (inverted) one: the weight of
/// a node in both trees' SAH costs.
fn half_area(lo: [f32; 3], hi: [f32; 3]) -> f64 {
    let d = (Vec3::from(hi) - Vec3::from(lo)).as_dvec3();
    if d.min_element() < 0.0 {
        0.0
    } else {
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// A node in the flattened layout (encoding above).
fn node(bounds: Aabb, left_or_first: u32, count: u32) -> BvhNode {
    BvhNode { bmin: bounds.min.to_array(), left_or_first, bmax: bounds.max.to_array(), count }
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

    /// The tree's surface-area-heuristic cost: the expected node visits plus triangle tests of a
    /// ray that crosses the root's box, each node weighted by its box's area over the root's
    /// (a visit and a test both cost 1, as in the build). 0 for the empty scene or a flat root.
    pub fn sah_cost(&self) -> f64 {
        let area = |n: &BvhNode| half_area(n.bmin, n.bmax);
        let root = self.nodes.first().filter(|_| !self.is_empty()).map_or(0.0, area);
        if root <= 0.0 {
            return 0.0;
        }
        let weight = |n: &BvhNode| if n.count == 0 { 1.0 } else { f64::from(n.count) };
        self.nodes.iter().map(|n| area(n) * weight(n)).sum::<f64>() / root
    }

    /// The triangles in BVH order for the GPU, with the original index's bits in `p0[3]`.
    pub fn gpu_triangles(&self, tris: &[[Vec3; 3]]) -> Vec<GpuTriangle> {
        self.gpu_triangles_flagged(tris, &[])
    }

    /// [`Bvh::gpu_triangles`] with each triangle's `TRI_MASKED` flag (from `flags`, by original
    /// index; missing: 0) in p1.w's bits, for the shader's alpha test.
    pub fn gpu_triangles_flagged(&self, tris: &[[Vec3; 3]], flags: &[u32]) -> Vec<GpuTriangle> {
        let mut out = vec![GpuTriangle::default(); self.order.len()];
        self.write_gpu_triangles(tris, flags, &mut out);
        out
    }

    /// [`Bvh::gpu_triangles_flagged`] written into `out` (one element a triangle in BVH order),
    /// in parallel: the upload fills its staging memory so (48 MB at a million triangles).
    /// `order` indexes `tris` (they built this tree); a mismatched list gets degenerate
    /// triangles, which no ray hits.
    pub fn write_gpu_triangles(&self, tris: &[[Vec3; 3]], flags: &[u32], out: &mut [GpuTriangle]) {
        out.par_iter_mut().zip(self.order.par_iter()).for_each(|(g, &i)| {
            let [p0, p1, p2] = tris.get(i as usize).copied().unwrap_or([Vec3::ZERO; 3]);
            let masked = flags.get(i as usize).copied().unwrap_or(0) & crate::layout::TRI_MASKED;
            *g = GpuTriangle {
                p0: [p0.x, p0.y, p0.z, f32::from_bits(i)],
                p1: [p1.x, p1.y, p1.z, f32::from_bits(masked)],
                p2: [p2.x, p2.y, p2.z, 0.0],
            };
        });
    }
}

#[cfg(test)]
mod tests {
    use super::sah::median_levels;
    use super::traversal::TraversalRay;
    use super::*;
    use crate::accel::watertight;
    use glam::Vec3A;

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

    /// The parallel build splits the same primitives in the same order as one thread does, so
    /// the tree is the same whatever the threshold (and so whatever the core count).
    #[test]
    fn parallel_build_is_the_sequential_tree() {
        let mut u = uniform(7);
        let tris: Vec<[Vec3; 3]> = (0..5000)
            .map(|_| {
                let c = Vec3::new(u(), u(), u()) * 10.0;
                [c, c + Vec3::new(u(), u(), 0.0) * 0.3, c + Vec3::new(0.0, u(), u()) * 0.3]
            })
            .collect();
        let one_thread = super::sah::build_with_limits(&tris, MAX_DEPTH, usize::MAX);
        for parallel_min in [2, 64, 1000] {
            assert_eq!(super::sah::build_with_limits(&tris, MAX_DEPTH, parallel_min), one_thread, "{parallel_min}");
        }
        assert_eq!(build(&tris), one_thread);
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
