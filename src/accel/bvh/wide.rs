//! The 4-wide BVH the compute shader traverses (`bvh_traverse` in trace_bvh.glsl), collapsed
//! from the binary SAH tree, and its CPU twin.
//!
//! Why wide: every step of a binary traversal fetches two child boxes, tests them and usually
//! pushes or pops the stack; a 4-wide node tests its four children's boxes from one 64-byte fetch
//! (boxes compressed to bytes, `quantize.rs`), so a ray takes about half the steps and fetches
//! half the words (Wald et al., "Getting Rid of Packets", 2008; Ylitie et al., "Efficient
//! Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs", HPG 2017). Measured: 1.3-2x
//! the binary tree's trace rate on meshes of 10 k-1 M triangles, 0.9x on the 32-triangle Cornell
//! box (docs/performance/backends.md).
//!
//! Collapse: a wide node stands for a binary interior node, and its children are that node's
//! grandchildren (a child that is a leaf stays itself). Each wide level so takes two binary
//! levels, which bounds the wide depth by half the binary depth cap and the stack below.
//!
//! A child word (`child[i]`, constants in common.glsl): `BVH_WIDE_EMPTY` for an unused slot;
//! with `BVH_WIDE_LEAF` set, a leaf of `((word >> BVH_WIDE_COUNT_SHIFT) & 15) + 1` triangles
//! from BVH-order index `word & BVH_WIDE_FIRST_MASK`; otherwise the index of a wide node. Node 0
//! is the root; the empty scene is a root with every slot empty.

use glam::Vec3;
use rayon::prelude::*;

use super::chunks::Chunks;
use super::quantize::{child_box, quantize};
use super::traversal::pop_closer;
use super::traversal::{test_leaf, Best, TraversalRay, Traverse};
use super::{half_area, Bvh, BvhNode, Hit, Visits, MAX_DEPTH};
use crate::layout::{
    BvhWideNode, BVH_WIDE_COUNT_SHIFT, BVH_WIDE_EMPTY, BVH_WIDE_FIRST_MASK, BVH_WIDE_LEAF, BVH_WIDE_STACK,
};

/// Children of a wide node.
pub const WIDTH: usize = 4;
/// Traversal stack entries (`BVH_WIDE_STACK` in common.glsl): a wide node pushes at most
/// `WIDTH - 1` children, and a path has at most `MAX_DEPTH / 2` wide interior nodes.
pub const STACK_SIZE: usize = BVH_WIDE_STACK as usize;
const _: () = assert!(STACK_SIZE >= (WIDTH - 1) * MAX_DEPTH / 2);
/// Most triangles a wide leaf encodes (the count field's 4 bits).
const MAX_WIDE_LEAF: u32 = 16;

/// A 4-wide BVH over the triangles of the binary tree it came from, in that tree's order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WideBvh {
    pub nodes: Vec<BvhWideNode>,
    pub order: Vec<u32>,
}

/// A child slot while collapsing: its box and its word.
type Slot = ([f32; 3], [f32; 3], u32);

impl Bvh {
    /// This tree collapsed to 4 wide (module comment); the triangles keep their BVH order.
    /// Panics if a leaf starts past `BVH_WIDE_FIRST_MASK` (134 M triangles, beyond any GPU
    /// buffer of 48-byte triangles) or holds more than 16 (the build makes at most 8).
    pub fn wide(&self) -> WideBvh {
        let nodes = match self.nodes.first() {
            _ if self.is_empty() => vec![empty_node()],
            Some(root) if root.count > 0 => {
                let mut root_leaf = empty_node();
                fill(&mut root_leaf, &[self.slot(0)]);
                vec![root_leaf]
            }
            _ => self.subtree(0, 0).flatten(relocate),
        };
        WideBvh { nodes, order: self.order.clone() }
    }

    /// The wide subtree of binary interior node `i`, its root at 0 and its words relative to it:
    /// the first `PARALLEL_LEVELS` wide levels collapse their children on separate cores, the
    /// rest in place ([`Bvh::emit`]). Either way the nodes come out in the same depth-first order.
    fn subtree(&self, i: usize, level: usize) -> Chunks<BvhWideNode> {
        if level >= PARALLEL_LEVELS {
            let mut out = vec![empty_node()];
            self.emit(i, 0, &mut out);
            return Chunks::new(out);
        }
        let (mut slots, len) = self.grandchildren(i);
        let interior: Vec<usize> = (0..len).filter(|&k| slots[k].2 & BVH_WIDE_LEAF == 0).collect();
        let subtrees: Vec<Chunks<BvhWideNode>> =
            interior.par_iter().map(|&k| self.subtree(slots[k].2 as usize, level + 1)).collect();
        let mut after_root = 1;
        for (&k, sub) in interior.iter().zip(&subtrees) {
            slots[k].2 = after_root as u32;
            after_root += sub.len();
        }
        let mut root = empty_node();
        fill(&mut root, &slots[..len]);
        let mut out = Chunks::new(vec![root]);
        subtrees.into_iter().for_each(|sub| out.append(sub));
        out
    }

    /// The slots of binary interior node `i`'s grandchildren (a child that is a leaf stands for
    /// itself), interior ones holding their binary index.
    fn grandchildren(&self, i: usize) -> ([Slot; WIDTH], usize) {
        let mut slots = [([0.0; 3], [0.0; 3], 0); WIDTH];
        let mut len = 0;
        for c in self.children(i) {
            let mut take = |g: usize| {
                slots[len] = self.slot(g);
                len += 1;
            };
            match self.nodes[c].count {
                0 => self.children(c).for_each(&mut take),
                _ => take(c),
            }
        }
        (slots, len)
    }

    /// Fills wide node `at` with the grandchildren of binary interior node `i`, emitting the
    /// interior ones after it, depth first.
    fn emit(&self, i: usize, at: usize, out: &mut Vec<BvhWideNode>) {
        let (mut slots, len) = self.grandchildren(i);
        for s in slots[..len].iter_mut().filter(|s| s.2 & BVH_WIDE_LEAF == 0) {
            let (binary, wide) = (s.2 as usize, out.len());
            out.push(empty_node());
            s.2 = wide as u32;
            self.emit(binary, wide, out);
        }
        fill(&mut out[at], &slots[..len]);
    }

    fn children(&self, i: usize) -> impl Iterator<Item = usize> {
        [i + 1, self.nodes[i].left_or_first as usize].into_iter()
    }

    /// Node `i`'s box and word: a leaf's encoded range, or (replaced by `emit`) the binary index
    /// of an interior node.
    fn slot(&self, i: usize) -> Slot {
        let n: &BvhNode = &self.nodes[i];
        let word = match n.count {
            0 => i as u32,
            count => {
                assert!(n.left_or_first <= BVH_WIDE_FIRST_MASK, "wide BVH: leaf at triangle {}", n.left_or_first);
                assert!(count <= MAX_WIDE_LEAF, "wide BVH: leaf of {count} triangles");
                BVH_WIDE_LEAF | (count - 1) << BVH_WIDE_COUNT_SHIFT | n.left_or_first
            }
        };
        (n.bmin, n.bmax, word)
    }
}

/// Wide levels whose children collapse in parallel: up to 4^3 = 64 tasks, plenty for the cores
/// a machine has, while each stays large enough to be worth a task.
const PARALLEL_LEVELS: usize = 3;

/// Moves a wide node's words by `shift` (`Chunks::flatten`).
fn relocate(n: &mut BvhWideNode, shift: u32) {
    for w in n.child.iter_mut().filter(|w| **w & BVH_WIDE_LEAF == 0) {
        *w += shift;
    }
}

fn empty_node() -> BvhWideNode {
    BvhWideNode { child: [BVH_WIDE_EMPTY; WIDTH], ..Default::default() }
}

fn fill(node: &mut BvhWideNode, slots: &[Slot]) {
    let mut boxes = [([0.0; 3], [0.0; 3]); WIDTH];
    for (b, &(lo, hi, _)) in boxes.iter_mut().zip(slots) {
        *b = (lo, hi);
    }
    quantize(node, &boxes[..slots.len()]);
    for (k, &(_, _, word)) in slots.iter().enumerate() {
        node.child[k] = word;
    }
}

/// A leaf word's triangle range in BVH order.
fn leaf_range(word: u32) -> std::ops::Range<usize> {
    let first = (word & BVH_WIDE_FIRST_MASK) as usize;
    first..first + ((word >> BVH_WIDE_COUNT_SHIFT) & 15) as usize + 1
}

/// The stack key of a hit child: its entry distance's bits (monotonic for t >= 0; -0 as 0) with
/// the slot in the two low bits, so keys are distinct and sort nearest first; distances within
/// 3 ulps of each other (ties included) go by slot.
fn key(t: f32, slot: usize) -> u32 {
    let bits = if t > 0.0 { t.to_bits() } else { 0 };
    (bits & !3) | slot as u32
}

impl WideBvh {
    /// Wide nodes on the longest root-to-leaf path (the root alone: 1).
    pub fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut stack = vec![(0usize, 1usize)];
        while let Some((i, d)) = stack.pop() {
            deepest = deepest.max(d);
            let inner = self.nodes.get(i).into_iter().flat_map(|n| n.child).filter(|w| w & BVH_WIDE_LEAF == 0);
            stack.extend(inner.map(|w| (w as usize, d + 1)));
        }
        deepest
    }

    /// The expected wide-node visits plus triangle tests of a ray that crosses the root's box,
    /// each weighted by its box's area over the root's (the wide analogue of [`Bvh::sah_cost`]).
    pub fn sah_cost(&self) -> f64 {
        let slots = |n: &BvhWideNode| {
            let n = *n;
            (0..WIDTH).filter(move |&k| n.child[k] != BVH_WIDE_EMPTY).map(move |k| {
                let (lo, hi) = child_box(&n, k);
                (lo, hi, n.child[k])
            })
        };
        let bounds = |n: &BvhWideNode| {
            slots(n).fold(([f32::MAX; 3], [-f32::MAX; 3]), |(lo, hi), (l, h, _)| {
                (Vec3::from(lo).min(l.into()).to_array(), Vec3::from(hi).max(h.into()).to_array())
            })
        };
        let root = self.nodes.first().map_or(0.0, |n| {
            let (lo, hi) = bounds(n);
            half_area(lo, hi)
        });
        if root <= 0.0 {
            return 0.0;
        }
        let mut total = 0.0;
        for n in &self.nodes {
            let (lo, hi) = bounds(n);
            total += half_area(lo, hi);
            for (l, h, w) in slots(n).filter(|s| s.2 & BVH_WIDE_LEAF != 0) {
                total += half_area(l, h) * leaf_range(w).len() as f64;
            }
        }
        total / root
    }
}

/// Counts as the shader does with COUNT_TRAVERSAL: a visit per wide node fetched, a test per leaf
/// triangle.
impl Traverse for WideBvh {
    /// `bvh_traverse` of trace_bvh.glsl, step for step: at a wide node test the four boxes, sort
    /// the hits by key, go to the nearest and push the others farthest first; at a leaf test its
    /// triangles; then pop the next entry not beyond the closest hit so far. (The shader nests
    /// the node steps in a loop of their own, which changes how a SIMD group waits, not the steps
    /// a ray takes.)
    fn traverse(
        &self,
        tris: &[[Vec3; 3]],
        origin: Vec3,
        dir: Vec3,
        tmax: f32,
        any_hit: bool,
        visits: &mut Visits,
    ) -> Option<Hit> {
        let ray = TraversalRay::new(origin, dir);
        let mut best = Best { hit: None, t: tmax };
        let mut stack = [(0u32, 0.0f32); STACK_SIZE];
        let mut sp = 0;
        let mut entry = 0u32;
        loop {
            if entry & BVH_WIDE_LEAF != 0 {
                if test_leaf(&self.order, tris, &ray, leaf_range(entry), tmax, any_hit, &mut best, visits) {
                    return best.hit;
                }
            } else if let Some(n) = self.nodes.get(entry as usize) {
                visits.nodes += 1;
                let hits = child_hits(&ray, n, best.t);
                // A miss keys as u32::MAX and sorts last, as in the GLSL's sorting network.
                let mut keys: [(u32, usize); WIDTH] =
                    std::array::from_fn(|k| (hits[k].map_or(u32::MAX, |t| key(t, k)), k));
                keys.sort_unstable();
                let hit_count = hits.iter().flatten().count();
                if let Some((&(_, nearest), rest)) = keys[..hit_count].split_first() {
                    for &(_, k) in rest.iter().rev() {
                        // Built trees never fill it (STACK_SIZE's bound); the guard keeps a
                        // hand-made tree from overrunning it, as in the GLSL.
                        debug_assert!(sp < STACK_SIZE, "a built tree overflowed the traversal stack");
                        if sp < STACK_SIZE {
                            stack[sp] = (n.child[k], hits[k].unwrap_or(0.0));
                            sp += 1;
                        }
                    }
                    entry = n.child[nearest];
                    continue;
                }
            }
            match pop_closer(&stack, &mut sp, best.t) {
                Some(e) => entry = e,
                None => return best.hit,
            }
        }
    }
}

/// The slab test of each child's box clipped to (0, tbest]: its entry distance where it is hit.
fn child_hits(ray: &TraversalRay, n: &BvhWideNode, tbest: f32) -> [Option<f32>; WIDTH] {
    std::array::from_fn(|k| {
        if n.child[k] == BVH_WIDE_EMPTY {
            return None;
        }
        let (lo, hi) = child_box(n, k);
        ray.slab(lo.into(), hi.into(), tbest)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::build;

    fn scatter(n: usize) -> Vec<[Vec3; 3]> {
        let mut u = crate::accel::bvh::uniform(11);
        (0..n)
            .map(|_| {
                let c = Vec3::new(u(), u(), u()) * 20.0;
                [c, c + Vec3::new(u(), u(), 0.0), c + Vec3::new(0.0, u(), u())]
            })
            .collect()
    }

    #[test]
    fn empty_and_single_triangle_trees() {
        let empty = build(&[]).wide();
        assert_eq!(empty.nodes, vec![empty_node()]);
        assert!(empty.intersect(&[], Vec3::ZERO, Vec3::X, f32::MAX).is_none());
        let tri = [[Vec3::ZERO, Vec3::X, Vec3::Y]];
        let one = build(&tri).wide();
        assert_eq!(one.nodes.len(), 1);
        assert_eq!(one.nodes[0].child, [BVH_WIDE_LEAF, BVH_WIDE_EMPTY, BVH_WIDE_EMPTY, BVH_WIDE_EMPTY]);
        let hit = one.intersect(&tri, Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z, 10.0).expect("hit");
        assert_eq!((hit.triangle, hit.t), (0, 1.0));
    }

    /// The parallel top levels lay the nodes out as the one-pass collapse does.
    #[test]
    fn parallel_collapse_is_the_sequential_one() {
        let bvh = build(&scatter(3000));
        let sequential = bvh.subtree(0, PARALLEL_LEVELS).flatten(relocate);
        assert_eq!(bvh.wide().nodes, sequential);
        assert!(sequential.len() > 64, "the tree is deep enough to use the parallel levels");
    }

    /// Each wide slot's decoded box contains the binary node it stands for, which is what keeps
    /// the compressed tree watertight.
    #[test]
    fn wide_slots_contain_their_binary_nodes() {
        let bvh = build(&scatter(2000));
        let wide = bvh.wide();
        let mut stack = vec![(0usize, 0usize)];
        while let Some((w, b)) = stack.pop() {
            let (slots, len) = bvh.grandchildren(b);
            for (k, (lo, hi, word)) in slots[..len].iter().enumerate() {
                let (dlo, dhi) = child_box(&wide.nodes[w], k);
                assert!((0..3).all(|a| dlo[a] <= lo[a] && dhi[a] >= hi[a]), "node {w} slot {k}");
                let child = wide.nodes[w].child[k];
                if word & BVH_WIDE_LEAF == 0 {
                    stack.push((child as usize, *word as usize));
                } else {
                    assert_eq!(child, *word);
                }
            }
        }
    }
}
