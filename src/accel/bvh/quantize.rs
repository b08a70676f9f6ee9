//! The compressed child boxes of a wide node (after Ylitie, Karras and Laine, "Efficient
//! Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs", HPG 2017): per axis the node
//! keeps an origin and a power-of-two step, and each child plane is an 8-bit count of steps from
//! the origin. A node is then 64 bytes instead of 128, and a compute traversal that waits on its
//! loads (lavapipe gathers every 32-bit word of a node separately) fetches half as much a visit.
//!
//! The planes are rounded outwards and checked in the arithmetic the traversal uses (one f32
//! multiply by an exact power of two, one rounded add, `precise` in the GLSL), so every
//! decoded box contains its child's exact box and no ray that hits a triangle can miss a box above
//! it: the watertight guarantee survives the compression.

use crate::layout::BvhWideNode;

/// A child's box: its minimum and maximum corners.
pub(super) type ChildBox = ([f32; 3], [f32; 3]);

/// The step of a stored exponent byte: 2^(byte - 127), a normal f32 for bytes 1..=254.
pub(super) fn step(byte: u32) -> f32 {
    f32::from_bits(byte << 23)
}

/// A decoded plane, as `bvh_planes` in trace_bvh.glsl computes it.
pub(super) fn plane(origin: f32, q: u32, step: f32) -> f32 {
    origin + q as f32 * step
}

/// The decoded box of child `k` of `n`.
pub(super) fn child_box(n: &BvhWideNode, k: usize) -> ChildBox {
    let axis =
        |a: usize, q: &[u32; 4]| plane(n.origin[a], (q[a] >> (8 * k)) & 255, step((n.scale_exp >> (8 * a)) & 255));
    ([axis(0, &n.q_lo), axis(1, &n.q_lo), axis(2, &n.q_lo)], [axis(0, &n.q_hi), axis(1, &n.q_hi), axis(2, &n.q_hi)])
}

/// Writes the origin, steps and 8-bit planes of `boxes` (child k in byte k) into `node`.
pub(super) fn quantize(node: &mut BvhWideNode, boxes: &[ChildBox]) {
    for a in 0..3 {
        let origin = boxes.iter().map(|b| b.0[a]).fold(f32::INFINITY, f32::min);
        let top = boxes.iter().map(|b| b.1[a]).fold(-f32::INFINITY, f32::max);
        let byte = step_byte(origin, top);
        let s = step(byte);
        // 1 / s is exact (a power of two), so the f64 ratio below is the exact one.
        let inv = 1.0 / f64::from(s);
        node.origin[a] = origin;
        node.scale_exp |= byte << (8 * a);
        for (k, (lo, hi)) in boxes.iter().enumerate() {
            node.q_lo[a] |= round_down(origin, lo[a], s, inv) << (8 * k);
            node.q_hi[a] |= round_up(origin, hi[a], s, inv) << (8 * k);
        }
    }
}

/// The smallest exponent byte whose 255 steps from `origin` reach `top` as decoded.
fn step_byte(origin: f32, top: f32) -> u32 {
    let range = (f64::from(top) - f64::from(origin)) / 255.0;
    // ceil(log2(range)) from the bits: the exponent, plus one unless a power of two.
    let guess = if range > 0.0 {
        let bits = range.to_bits();
        let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
        e + i64::from(bits & ((1 << 52) - 1) != 0) + 127
    } else {
        1
    };
    let mut byte = guess.clamp(1, 254) as u32;
    while byte > 1 && plane(origin, 255, step(byte - 1)) >= top {
        byte -= 1;
    }
    while byte < 254 && plane(origin, 255, step(byte)) < top {
        byte += 1;
    }
    byte
}

/// A q with a decoded plane at or below `v`: the exact ratio's floor, lowered while rounding
/// puts its plane above `v` (0 decodes to the origin, the least plane).
fn round_down(origin: f32, v: f32, s: f32, inv: f64) -> u32 {
    // A cast truncates, which is the floor of a non-negative ratio (f64::floor is a libm call
    // on the baseline x86-64 target, and the collapse makes 24 of these a node).
    let mut q = ((f64::from(v) - f64::from(origin)) * inv).clamp(0.0, 255.0) as u32;
    while q > 0 && plane(origin, q, s) > v {
        q -= 1;
    }
    q
}

/// A q with a decoded plane at or above `v`: the exact ratio's ceiling, raised while rounding
/// puts its plane below `v` (255 reaches the node's top, `step_byte`).
fn round_up(origin: f32, v: f32, s: f32, inv: f64) -> u32 {
    let x = ((f64::from(v) - f64::from(origin)) * inv).clamp(0.0, 255.0);
    let mut q = x as u32;
    q += u32::from(f64::from(q) < x);
    while q < 255 && plane(origin, q, s) < v {
        q += 1;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contains(outer: ChildBox, inner: ChildBox) -> bool {
        (0..3).all(|a| outer.0[a] <= inner.0[a] && outer.1[a] >= inner.1[a])
    }

    #[test]
    fn decoded_boxes_contain_their_children_and_are_tight() {
        let cases: Vec<Vec<ChildBox>> = vec![
            vec![([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]), ([0.5, -2.0, 3.0], [0.75, 7.0, 3.0])],
            // Far from the origin, where one step is a few ulps of the coordinates.
            vec![
                ([1.0e6, 1.0e6, -1.0e6], [1.0e6 + 0.01, 1.0e6 + 1.0, -1.0e6 + 0.1]),
                ([1.0e6, 1.0e6, -1.0e6], [1.0e6, 1.0e6, -1.0e6]),
            ],
            // A flat node and tiny extents.
            vec![([3.0, 3.0, 3.0], [3.0, 3.0, 3.0]), ([3.0, 3.0, 3.0], [3.0, 3.0 + 1e-30, 3.0])],
            // Huge extents.
            vec![([-1.0e18, -5.0, 0.0], [1.0e18, 5.0, 1.0e-3]), ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])],
        ];
        for boxes in cases {
            let mut n = BvhWideNode::default();
            quantize(&mut n, &boxes);
            for (k, b) in boxes.iter().enumerate() {
                let d = child_box(&n, k);
                assert!(contains(d, *b), "{k}: decoded {d:?} does not contain {b:?}");
                // At most one step wider on each side than the exact box, plus its rounding.
                for a in 0..3 {
                    let s = step((n.scale_exp >> (8 * a)) & 255);
                    let ulp = f32::EPSILON * n.origin[a].abs().max(b.1[a].abs());
                    assert!(b.0[a] - d.0[a] <= s + ulp && d.1[a] - b.1[a] <= s + ulp, "{k} axis {a}: {d:?} vs {b:?}");
                }
            }
        }
    }
}
