//! Host twin of shaders/geometry.glsl: the geometric edge test of geometry-aware decisions
//! (`--metric geometry|both`) on packed first hits (`sampling::geometry`). The same integer and
//! correctly rounded float operations in the same order, so the host decides exactly as the GPU
//! did on what the GPU stored.

use crate::sampling::geometry::{PackedGeo, MISS};
use crate::sampling::lattice::{neighbour_pairs, Support};
use crate::sampling::Level;

/// cos² 25°: neighbouring normals further apart are an edge.
pub const NORMAL_COS2: f32 = 0.821_393_8;
/// A depth edge: the sample's inverse distance departs from its pair's mean by more than 2 % of it.
pub const DEPTH_REL: f32 = 0.02;

/// The octahedral normal in units of 1/127, unnormalised (exact small integers).
pub fn normal(g: PackedGeo) -> [f32; 3] {
    let byte = |shift: u32| f32::from(((g[1] >> shift) & 0xff) as u8 as i8).clamp(-127.0, 127.0);
    let (mut x, mut y) = (byte(0), byte(8));
    let z = 127.0 - x.abs() - y.abs();
    if z < 0.0 {
        let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
        (x, y) = ((127.0 - y.abs()) * sign(x), (127.0 - x.abs()) * sign(y));
    }
    [x, y, z]
}

pub fn inv_distance(g: PackedGeo) -> f32 {
    half::f16::from_bits((g[1] >> 16) as u16).to_f32()
}

fn normals_apart(a: [f32; 3], b: [f32; 3]) -> bool {
    let dot = |p: [f32; 3], q: [f32; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
    let d = dot(a, b);
    d < 0.0 || d * d < NORMAL_COS2 * (dot(a, a) * dot(b, b))
}

/// Sample c between neighbours a and b: another object (or a miss beside a hit), a normal more
/// than 25° off, or a step in inverse distance.
pub fn geometric_edge(c: PackedGeo, a: PackedGeo, b: PackedGeo) -> bool {
    if a[0] != c[0] || b[0] != c[0] {
        return true;
    }
    if c[0] == MISS {
        return false;
    }
    let nc = normal(c);
    if normals_apart(nc, normal(a)) || normals_apart(nc, normal(b)) {
        return true;
    }
    let wc = inv_distance(c);
    let mean = 0.5 * (inv_distance(a) + inv_distance(b));
    (wc - mean).abs() > DEPTH_REL * wc
}

/// Whether sample (i, j) of a level sees a geometric edge with any of its pairs (a missing
/// member standing in as the sample, as for colour).
pub fn has_geometric_edge(level: &Level, geo: &[PackedGeo], i: i32, j: i32) -> bool {
    let (w, h) = (level.width as i32, level.height as i32);
    let at = |(x, y): (i32, i32)| {
        let inside = x >= 0 && y >= 0 && x < w && y < h;
        inside.then(|| geo[(y * w + x) as usize])
    };
    let c = at((i, j)).expect("the sample is in its level");
    neighbour_pairs(level.is_tri(), i, j).into_iter().any(|(a, b)| match (at(a), at(b)) {
        (None, None) => false,
        (a, b) => geometric_edge(c, a.unwrap_or(c), b.unwrap_or(c)),
    })
}

/// The first hit an interpolated sample stands for: its parent's object and normal; its inverse
/// distance interpolated with the colour's weights when every contributing tap shows that object
/// (as f32, before the GPU rounds it to a half float).
pub fn interpolated_geo(support: &Support, coarse: &Level, geo: &[PackedGeo]) -> (PackedGeo, Option<f32>) {
    let at = |(i, j): (i32, i32)| geo[(j as u32 * coarse.width + i as u32) as usize];
    let g = at(support.parent);
    if g[0] == MISS {
        return (g, None);
    }
    let mut w = 0.0f32;
    for &(tap, weight) in &support.taps {
        if weight > 0.0 {
            let t = at(tap);
            if t[0] != g[0] {
                return (g, None);
            }
            w += weight * inv_distance(t);
        }
    }
    (g, Some(w))
}
