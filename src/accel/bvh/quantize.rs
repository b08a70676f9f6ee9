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
        let (mut origin, mut top) = (f32::INFINITY, -f32::INFINITY);
        for b in boxes {
            origin = origin.min(b.0[a]);
            top = top.max(b.1[a]);
        }
        let byte = step_byte(origin, top);
        let s = step(byte);
        node.origin[a] = origin;
        // The three axes share one word; the planes have a word each.
        node.scale_exp |= byte << (8 * a);
        let (lo, hi) = planes(origin, s, boxes, a);
        node.q_lo[a] = lo;
        node.q_hi[a] = hi;
    }
}

/// Axis `a`'s lower and upper planes of every child, a byte each, as [`round_down`] and
/// [`round_up`] give them, 1.7x as fast in the collapse (whose time the quantization was most
/// of): both start from the ratio's floor and ceiling, which decode at or below and at or above
/// the plane whenever the f64 ratio is exact (1 / step is a power of two, and an f32 difference
/// fits an f64 unless the two are far apart), so their loops only move a plane whose ratio was
/// rounded. Here every plane's start is checked in one pass, and only an axis where one fails
/// is done plane by plane.
fn planes(origin: f32, s: f32, boxes: &[ChildBox], a: usize) -> (u32, u32) {
    let inv = 1.0 / f64::from(s);
    let o = f64::from(origin);
    let (mut lo_word, mut hi_word) = (0u32, 0u32);
    let mut exact = true;
    for (k, (lo, hi)) in boxes.iter().enumerate() {
        let (v_lo, v_hi) = (lo[a], hi[a]);
        // Non-negative ratios (the origin is the least plane): a cast is the floor.
        let q_lo = ((f64::from(v_lo) - o) * inv).clamp(0.0, 255.0) as u32;
        let x = ((f64::from(v_hi) - o) * inv).clamp(0.0, 255.0);
        let q_hi = x as u32 + u32::from(f64::from(x as u32) < x);
        exact &= plane(origin, q_lo, s) <= v_lo && (q_hi == 255 || plane(origin, q_hi, s) >= v_hi);
        lo_word |= q_lo << (8 * k);
        hi_word |= q_hi << (8 * k);
    }
    if exact {
        return (lo_word, hi_word);
    }
    let (mut lo_word, mut hi_word) = (0u32, 0u32);
    for (k, (lo, hi)) in boxes.iter().enumerate() {
        lo_word |= round_down(origin, lo[a], s, inv) << (8 * k);
        hi_word |= round_up(origin, hi[a], s, inv) << (8 * k);
    }
    (lo_word, hi_word)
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

    /// The one-pass planes are those of `round_down` and `round_up` plane by plane: on random
    /// boxes near and far from their origin, and on one whose ratio f64 rounds up across a whole
    /// step (origin -2^100, a plane just below 0: exactly 128 - 1e-20/2^93 steps up, rounded to
    /// 128, which decodes to 0, above the plane), which only the plane-by-plane path gets right.
    #[test]
    fn one_pass_planes_are_the_plane_by_plane_ones() {
        let mut u = crate::accel::bvh::uniform(7);
        let mut cases: Vec<Vec<ChildBox>> = (0..20_000)
            .map(|case| {
                let (centre, size) = [(0.0, 1.0), (1.0e6, 0.01), (-3.0e4, 1.0e-3), (0.0, 1.0e12)][case % 4];
                (0..1 + case % 4)
                    .map(|_| {
                        let lo = [0; 3].map(|_| centre + size * (u() - 0.5));
                        (lo, lo.map(|l| l + size * u() * u()))
                    })
                    .collect()
            })
            .collect();
        let far = -(2.0f32.powi(100));
        cases.push(vec![([far; 3], [far; 3]), ([-1.0e-20; 3], [1.0; 3])]);
        for (case, boxes) in cases.iter().enumerate() {
            for a in 0..3 {
                let origin = boxes.iter().map(|b| b.0[a]).fold(f32::INFINITY, f32::min);
                let top = boxes.iter().map(|b| b.1[a]).fold(-f32::INFINITY, f32::max);
                let s = step(step_byte(origin, top));
                let inv = 1.0 / f64::from(s);
                let mut want = (0, 0);
                for (k, (lo, hi)) in boxes.iter().enumerate() {
                    want.0 |= round_down(origin, lo[a], s, inv) << (8 * k);
                    want.1 |= round_up(origin, hi[a], s, inv) << (8 * k);
                }
                assert_eq!(planes(origin, s, boxes, a), want, "case {case} axis {a}: {boxes:?}");
            }
        }
        // The last case took the slow path: its second lower plane is one below the ratio's
        // rounded floor.
        let s = step(step_byte(far, 1.0));
        assert_eq!(s, 2.0f32.powi(93));
        let rounded = ((f64::from(-1.0e-20f32) - f64::from(far)) / f64::from(s)) as u32;
        let (lo, _) = planes(far, s, cases.last().unwrap(), 0);
        assert_eq!((rounded, (lo >> 8) & 255), (128, 127));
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
