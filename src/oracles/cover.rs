//! Coverage for thin features (`--coverage thin`): the host twin of
//! shaders/cover.comp.
//!
//! A feature thinner than a level's spacing h can fall between that level's samples: no sample
//! hits it, so no decision flags it and the finer levels interpolate it away. The scene knows
//! better: after each decision, every world triangle is projected with the frame camera, and a
//! *sliver* — a projected triangle whose smallest width (twice its area over its longest edge)
//! is under h — flags every sample of the level within h of its longest edge. The whole sliver
//! lies within its width of that edge (the opposite vertex's foot falls on the longest edge), so
//! every sample inside it is flagged, and with the support rule so is every finer sample whose
//! interpolation reads one of them.
//!
//! Choices:
//! - A triangle with a vertex on or behind the eye plane (view-space z ≤ 0) is skipped: its
//!   projection is unbounded, and the renderer has no near plane to clip it against.
//! - Visibility is not tested: an occluded sliver flags samples too (conservative: rays, not
//!   error). A dense mesh whose triangles are all under h flags all of its samples.
//! - The longest edge is clipped to the level's sample extent grown by h, which changes no
//!   distance that can be at most h (the ball of radius h around a sample lies inside it), and
//!   bounds the work of a triangle that reaches far off screen.
//!
//! [`flag_slivers`] computes the set in f32 in the shader's order of operations; `slack` (pixels)
//! widens (> 0) or narrows (< 0) both thresholds, so a test can check
//! `flag_slivers(−ε) ⊆ GPU ⊆ flag_slivers(+ε)` whatever the GPU's float rounding.

use crate::sampling::{bits, lattice, Level};
use crate::scene::Camera;
use glam::{Vec2, Vec3};

/// The frame camera as the GPU sees it (FrameUniforms: camera-relative eye, unit forward, right
/// and up scaled by tan(fov/2)·aspect and tan(fov/2)), and the screen in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenCamera {
    pub eye: Vec3,
    pub forward: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    pub screen: [u32; 2],
}

impl ScreenCamera {
    /// The frame camera of `camera` at a `width`×`height` screen, its eye at `eye` (the
    /// camera-relative eye the triangles are placed around): what the renderer uploads.
    pub fn of(camera: &Camera, eye: Vec3, width: u32, height: u32) -> ScreenCamera {
        let forward = (camera.target - camera.eye).normalize();
        let right = forward.cross(camera.up).normalize();
        let up = right.cross(forward);
        let tan_half = (camera.fov_y_deg.to_radians() * 0.5).tan();
        let aspect = width as f32 / height as f32;
        ScreenCamera { eye, forward, right: right * tan_half * aspect, up: up * tan_half, screen: [width, height] }
    }

    /// Screen position (pixels, origin top-left) of a point, None on or behind the eye plane:
    /// the inverse of camera.glsl `camera_dir`.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        // NaN is not in front either.
        let in_front = z > 0.0;
        if !in_front {
            return None;
        }
        let ndc_x = d.dot(self.right) / (z * self.right.dot(self.right));
        let ndc_y = d.dot(self.up) / (z * self.up.dot(self.up));
        let [w, h] = self.screen.map(|n| n as f32);
        Some(Vec2::new((ndc_x + 1.0) * 0.5 * w, (1.0 - ndc_y) * 0.5 * h))
    }
}

/// A projected triangle's sliver proxy: its longest edge and its smallest width (twice the area
/// over that edge; 0 for a triangle that projects to a point).
pub fn sliver(s: [Vec2; 3]) -> ([Vec2; 2], f32) {
    let edges = [(s[0], s[1]), (s[1], s[2]), (s[2], s[0])];
    let len2 = edges.map(|(a, b)| (b - a).length_squared());
    // The first of equal longest edges, as the shader picks it.
    let k = if len2[1] > len2[0] && len2[1] >= len2[2] {
        1
    } else if len2[2] > len2[0] && len2[2] > len2[1] {
        2
    } else {
        0
    };
    let area2 = (s[1] - s[0]).perp_dot(s[2] - s[0]).abs();
    let longest = len2[k].sqrt();
    let width = if longest > 0.0 { area2 / longest } else { 0.0 };
    ([edges[k].0, edges[k].1], width)
}

/// The part of segment a–b inside [lo, hi] (Liang–Barsky), None when it misses the box.
pub fn clip_segment(a: Vec2, b: Vec2, lo: Vec2, hi: Vec2) -> Option<[Vec2; 2]> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [(-d.x, a.x - lo.x), (d.x, hi.x - a.x), (-d.y, a.y - lo.y), (d.y, hi.y - a.y)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then(|| [a + d * t0, a + d * t1])
}

/// Squared distance from p to segment a–b.
pub fn distance2_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + d * t)).length_squared()
}

/// The box the level's sample positions lie in, grown by `r` on every side.
fn level_box(level: &Level, r: f32) -> (Vec2, Vec2) {
    let (o, h) = (Vec2::from(level.origin), level.spacing);
    // x from (½)·h to (w − 1 + ½ + ½)·h (a tri level's odd rows), y from ½·h to (n − ½)·h.
    let lo = o + Vec2::splat(0.5 * h - r);
    let hi = o + Vec2::new(level.width as f32 * h + r, (level.height as f32 - 0.5) * h + r);
    (lo, hi)
}

/// Candidate rows and, per row, columns of the samples within `r` of segment a–b: a superset,
/// one sample wider on every side than the exact range, so rounding never drops a candidate.
fn candidates(level: &Level, a: Vec2, b: Vec2, r: f32, mut visit: impl FnMut(i32, i32)) {
    let (o, h) = (Vec2::from(level.origin), level.spacing);
    let (w, n) = (level.width as i32, level.height as i32);
    let row = |y: f32| (y - o.y) / h - 0.5;
    let j0 = (row(a.y.min(b.y) - r).floor() as i32 - 1).max(0);
    let j1 = (row(a.y.max(b.y) + r).ceil() as i32 + 1).min(n - 1);
    for j in j0..=j1 {
        let y = o.y + (j as f32 + 0.5) * h;
        // The segment's x extent where it is within r of the row vertically.
        let (mut x0, mut x1) = (a.x.min(b.x), a.x.max(b.x));
        let dy = b.y - a.y;
        if dy != 0.0 {
            let ta = ((y - r - a.y) / dy).clamp(0.0, 1.0);
            let tb = ((y + r - a.y) / dy).clamp(0.0, 1.0);
            let (xa, xb) = (a.x + (b.x - a.x) * ta, a.x + (b.x - a.x) * tb);
            (x0, x1) = (xa.min(xb), xa.max(xb));
        }
        let shift = if level.is_tri() && (j & 1) == 1 { 0.5 } else { 0.0 };
        let col = |x: f32| (x - o.x) / h - 0.5 - shift;
        let i0 = (col(x0 - r).floor() as i32 - 1).max(0);
        let i1 = (col(x1 + r).ceil() as i32 + 1).min(w - 1);
        for i in i0..=i1 {
            visit(i, j);
        }
    }
}

/// Flag words (the layout of `bits.rs`) of `level`'s samples within h (+ `slack` pixels) of a
/// sliver (width < h + `slack`) among `triangles` (camera-relative world positions, as the
/// renderer uploads them).
pub fn flag_slivers(triangles: &[[Vec3; 3]], cam: &ScreenCamera, level: &Level, slack: f32) -> Vec<u32> {
    let mut words = vec![0u32; bits::words(level.width, level.height) as usize];
    let h = level.spacing;
    let r = h + slack;
    let (lo, hi) = level_box(level, r);
    for t in triangles {
        let [Some(s0), Some(s1), Some(s2)] = t.map(|p| cam.project(p)) else { continue };
        let (edge, width) = sliver([s0, s1, s2]);
        // A NaN width (a vertex projected to infinity) is no sliver, as on the GPU.
        let thin = width < h + slack;
        if !thin {
            continue;
        }
        let Some([a, b]) = clip_segment(edge[0], edge[1], lo, hi) else { continue };
        candidates(level, a, b, r, |i, j| {
            let p = Vec2::from(lattice::position(level, i, j));
            if distance2_to_segment(p, a, b) <= r * r {
                let (word, bit) = bits::locate(i as u32, j as u32, level.width);
                words[word] |= 1 << bit;
            }
        });
    }
    words
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{plan_levels, Lattice};

    /// A camera at the origin looking along +Z with y up (world +X is screen left), 90° field of
    /// view on a square screen, so the plane z = 1 maps [−1, 1]² onto the screen.
    fn camera(size: u32) -> ScreenCamera {
        ScreenCamera { eye: Vec3::ZERO, forward: Vec3::Z, right: Vec3::NEG_X, up: Vec3::Y, screen: [size, size] }
    }

    /// The world point at depth 1 that projects to screen position (x, y) of `camera(size)`.
    fn at(size: u32, x: f32, y: f32) -> Vec3 {
        let s = size as f32;
        Vec3::new(-(2.0 * x / s - 1.0), 1.0 - 2.0 * y / s, 1.0)
    }

    #[test]
    fn projection_inverts_the_camera_ray() {
        let c = camera(64);
        let p = c.project(at(64, 10.25, 40.5)).unwrap();
        assert!((p - Vec2::new(10.25, 40.5)).length() < 1e-4, "{p}");
        assert!(c.project(Vec3::new(0.0, 0.0, -1.0)).is_none());
        assert!(c.project(Vec3::new(1.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn width_is_twice_the_area_over_the_longest_edge() {
        let (edge, w) = sliver([Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(3.0, 0.5)]);
        assert_eq!(edge, [Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)]);
        assert!((w - 0.5).abs() < 1e-6);
        let (_, point) = sliver([Vec2::ONE; 3]);
        assert_eq!(point, 0.0);
    }

    #[test]
    fn clipping_keeps_the_inside_part() {
        let lo = Vec2::ZERO;
        let hi = Vec2::splat(10.0);
        let [a, b] = clip_segment(Vec2::new(-5.0, 5.0), Vec2::new(15.0, 5.0), lo, hi).unwrap();
        assert_eq!((a, b), (Vec2::new(0.0, 5.0), Vec2::new(10.0, 5.0)));
        assert!(clip_segment(Vec2::new(-5.0, 11.0), Vec2::new(15.0, 11.0), lo, hi).is_none());
        assert!(clip_segment(Vec2::new(-5.0, -1.0), Vec2::new(-1.0, 20.0), lo, hi).is_none());
    }

    /// Every sample within h of the sliver's edge and no other, on both lattices, against a
    /// brute-force scan of all samples.
    #[test]
    fn a_sliver_flags_exactly_the_samples_within_one_spacing() {
        let size = 32;
        for tri in [false, true] {
            let levels = plan_levels(size, size, 2, 3, tri, Lattice::Nested).unwrap();
            let level = levels[0];
            let h = level.spacing;
            // A diagonal wire 0.3 px wide, and a fat triangle that is no sliver.
            let (a, b) = (Vec2::new(3.3, 5.1), Vec2::new(27.7, 20.4));
            let n = (b - a).normalize().perp() * 0.3;
            let wire = [at(size, a.x, a.y), at(size, b.x, b.y), at(size, a.x + n.x, a.y + n.y)];
            let fat = [at(size, 2.0, 2.0), at(size, 30.0, 2.0), at(size, 2.0, 30.0)];
            let words = flag_slivers(&[wire, fat], &camera(size), &level, 0.0);
            let cam = camera(size);
            let s = [wire[0], wire[1], wire[2]].map(|p| cam.project(p).unwrap());
            let (edge, width) = sliver(s);
            assert!(width < h);
            let mut flagged = 0;
            for j in 0..level.height {
                for i in 0..level.width {
                    let p = Vec2::from(lattice::position(&level, i as i32, j as i32));
                    let d2 = distance2_to_segment(p, edge[0], edge[1]);
                    let want = d2 <= h * h;
                    if (d2 - h * h).abs() > 1e-3 {
                        assert_eq!(bits::traced(&words, i, j, level.width), want, "tri {tri}: ({i}, {j}) at {p}");
                    }
                    flagged += want as usize;
                }
            }
            // Along 29 px at h = 2, a band 2h wide: about 29 samples a row of the band's two.
            assert!((20..80).contains(&flagged), "tri {tri}: {flagged} flagged");
        }
    }

    #[test]
    fn a_triangle_behind_the_eye_or_off_screen_flags_nothing() {
        let size = 32;
        let level = plan_levels(size, size, 2, 3, true, Lattice::Nested).unwrap()[0];
        let behind = [Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.1, 0.0, -1.0), Vec3::new(0.0, 0.001, -1.0)];
        let off = [at(size, -40.0, 5.0), at(size, -20.0, 5.0), at(size, -30.0, 5.2)];
        let crossing = [Vec3::new(0.0, 0.0, -1.0), at(size, 16.0, 16.0), at(size, 16.1, 16.0)];
        let words = flag_slivers(&[behind, off, crossing], &camera(size), &level, 0.0);
        assert!(words.iter().all(|&w| w == 0));
        // Slack only ever adds samples.
        let on = [at(size, 4.0, 5.0), at(size, 20.0, 5.0), at(size, 12.0, 5.2)];
        let (narrow, wide) =
            (flag_slivers(&[on], &camera(size), &level, -0.01), flag_slivers(&[on], &camera(size), &level, 0.01));
        assert!(narrow.iter().zip(&wide).all(|(n, w)| n & !w == 0));
        assert!(narrow.iter().any(|&w| w != 0));
    }
}
