//! Host twin of temporal reprojection (static geometry, moving camera): where a sample of the
//! current frame was on the previous frame's screen, and whether the previous frame's sample
//! there saw the same surface (disocclusion). The GPU reprojection pass implements this.
//!
//! Conventions, all the renderer's (`Renderer::frame_uniforms`, shaders/camera.glsl):
//! - Screen positions are in pixels, origin at the top-left corner of the screen, x right, y
//!   down; pixel (x, y) covers [x, x + 1) × [y, y + 1) and its centre is (x + ½, y + ½). Any
//!   sample position (a level's lattice, jittered or not) may be reprojected, not only centres.
//! - The camera ray through screen position s is
//!   `forward + ndc.x · right · tan(fov/2) · aspect + ndc.y · up · tan(fov/2)` (not normalised;
//!   its forward component is 1) with ndc = (2 s.x / W − 1, 1 − 2 s.y / H), aspect = W / H,
//!   right = normalize(forward × camera up), up = right × forward.
//! - **Depth is the distance from the eye to the first hit along the normalised ray** — the
//!   Euclidean distance, what the trace pass records as the hit's `depth` (`h.t · length(d)`),
//!   not view-space z and not t of the unnormalised ray. A miss has depth −1 (any negative or
//!   non-finite depth counts as a miss); a miss is reprojected as a direction (a point at
//!   infinity: only the camera's rotation moves it).
//! - Computed in f64 from f32 inputs; an f32 implementation differs by rounding (about 1e−3 px at
//!   512² for scene-sized coordinates).
//!
//! The disocclusion test ([`HistoryTest`]) looks at the previous pixel that contains the
//! reprojected position (floor of each coordinate) and rejects it when the position is off
//! screen or behind the previous camera, hit and miss disagree, the materials differ, the
//! normals differ by more than an angle, or that pixel's surface point (its centre's ray at its
//! depth) lies off the current sample's tangent plane by more than a share of the depth (without a
//! normal: its depth differs from the expected one by more than that share). History colour can
//! then be fetched with any filter around the reprojected position; that, clamping and ageing
//! history out ("stale") are the GPU pass's to choose. [`HistoryTest::blend`] is what the pass
//! chose for its blend: in motion, every tap of its 4×4 fetch must pass the same test.

use crate::scene::Camera;
use glam::{DVec2, DVec3, Vec3};

/// The renderer's pinhole camera at a screen size, in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinhole {
    pub eye: DVec3,
    /// Unit view direction.
    pub forward: DVec3,
    /// Unit right and up vectors scaled by tan(fov/2)·aspect and tan(fov/2).
    pub right: DVec3,
    pub up: DVec3,
    pub width: u32,
    pub height: u32,
}

/// Where a sample was in the previous frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reprojected {
    /// Previous frame's screen position (pixels; may be off screen).
    pub screen: DVec2,
    /// Distance from the previous eye to the point (+∞ for a miss reprojected as a direction).
    pub depth: f64,
}

/// The centre of pixel (x, y).
pub fn pixel_centre(x: u32, y: u32) -> DVec2 {
    DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5)
}

/// Whether a recorded depth is a hit (finite and ≥ 0).
pub fn is_hit(depth: f32) -> bool {
    depth.is_finite() && depth >= 0.0
}

impl Pinhole {
    pub fn new(c: &Camera, width: u32, height: u32) -> Pinhole {
        let forward = (c.target.as_dvec3() - c.eye.as_dvec3()).normalize();
        let right = forward.cross(c.up.as_dvec3()).normalize();
        let up = right.cross(forward);
        let tan_half = (f64::from(c.fov_y_deg).to_radians() * 0.5).tan();
        let aspect = f64::from(width) / f64::from(height);
        Pinhole { eye: c.eye.as_dvec3(), forward, right: right * tan_half * aspect, up: up * tan_half, width, height }
    }

    /// The ray direction through a screen position (not normalised; forward component 1).
    pub fn direction(&self, screen: DVec2) -> DVec3 {
        let ndc_x = 2.0 * screen.x / f64::from(self.width) - 1.0;
        let ndc_y = 1.0 - 2.0 * screen.y / f64::from(self.height);
        self.forward + ndc_x * self.right + ndc_y * self.up
    }

    /// The point at `depth` (distance along the normalised ray) through a screen position.
    pub fn point(&self, screen: DVec2, depth: f64) -> DVec3 {
        self.eye + self.direction(screen).normalize() * depth
    }

    /// The screen position of a direction from the eye; None if it points behind the camera
    /// (or sideways: view-space z ≤ 0).
    pub fn project_direction(&self, d: DVec3) -> Option<DVec2> {
        let z = d.dot(self.forward);
        if z <= 0.0 || !z.is_finite() {
            return None;
        }
        let ndc_x = d.dot(self.right) / (z * self.right.length_squared());
        let ndc_y = d.dot(self.up) / (z * self.up.length_squared());
        Some(DVec2::new((ndc_x + 1.0) * 0.5 * f64::from(self.width), (1.0 - ndc_y) * 0.5 * f64::from(self.height)))
    }

    /// The screen position and depth of a world point; None behind the camera.
    pub fn project(&self, p: DVec3) -> Option<Reprojected> {
        let d = p - self.eye;
        self.project_direction(d).map(|screen| Reprojected { screen, depth: d.length() })
    }
}

/// Reprojects one sample of the current frame (screen position, depth) into the previous frame.
/// None when the point (or, for a miss, the direction) is behind the previous camera.
pub fn reproject_sample(current: &Pinhole, previous: &Pinhole, screen: DVec2, depth: f32) -> Option<Reprojected> {
    if is_hit(depth) {
        previous.project(current.point(screen, f64::from(depth)))
    } else {
        let d = current.direction(screen);
        previous.project_direction(d).map(|screen| Reprojected { screen, depth: f64::INFINITY })
    }
}

/// Reprojects every pixel centre of the current frame (`depth` row-major, one per pixel).
pub fn reproject(
    current: &Camera,
    previous: &Camera,
    width: u32,
    height: u32,
    depth: &[f32],
) -> Vec<Option<Reprojected>> {
    assert_eq!(depth.len(), width as usize * height as usize, "reproject: one depth a pixel");
    let (cur, prev) = (Pinhole::new(current, width, height), Pinhole::new(previous, width, height));
    (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| reproject_sample(&cur, &prev, pixel_centre(x, y), depth[(y * width + x) as usize]))
        .collect()
}

/// What a frame knows about each pixel's first hit (row-major, one per pixel): the depth (−1 on
/// a miss) and optionally the shading normal and the material (what the trace pass records).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surfaces {
    pub width: u32,
    pub height: u32,
    pub depth: Vec<f32>,
    pub normal: Option<Vec<Vec3>>,
    pub material: Option<Vec<u32>>,
}

impl Surfaces {
    /// From the trace pass's first-hit records (one per pixel: distance, octahedral normal x, y,
    /// material; −1 on a miss), as `Renderer::render_captured` returns them for a level whose
    /// samples are the screen's pixels. A miss gets material `u32::MAX` and a zero normal.
    pub fn from_hits(width: u32, height: u32, hits: &[[f32; 4]]) -> Surfaces {
        assert_eq!(hits.len(), width as usize * height as usize, "from_hits: one record a pixel");
        let hit = |h: &[f32; 4]| is_hit(h[0]);
        Surfaces {
            width,
            height,
            depth: hits.iter().map(|h| if hit(h) { h[0] } else { -1.0 }).collect(),
            normal: Some(
                hits.iter().map(|h| if hit(h) { decode_octahedral([h[1], h[2]]) } else { Vec3::ZERO }).collect(),
            ),
            material: Some(hits.iter().map(|h| if hit(h) { h[3] as u32 } else { u32::MAX }).collect()),
        }
    }
}

/// The unit normal of an octahedral encoding (the inverse of shaders/camera.glsl
/// `encode_normal`).
pub fn decode_octahedral(e: [f32; 2]) -> Vec3 {
    let (x, y) = (e[0], e[1]);
    let z = 1.0 - x.abs() - y.abs();
    let n = if z < 0.0 {
        Vec3::new((1.0 - y.abs()) * x.signum(), (1.0 - x.abs()) * y.signum(), z)
    } else {
        Vec3::new(x, y, z)
    };
    n.normalize_or_zero()
}

/// Why a pixel has no valid history.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejection {
    /// The point is behind the previous camera.
    Behind,
    /// The reprojected position is off the previous screen.
    OffScreen,
    /// One frame hit a surface there and the other saw the background.
    HitMiss,
    /// The previous pixel's surface point is off the current sample's plane (or its depth differs).
    Depth,
    Material,
    Normal,
    /// The camera moved and a tap of the history fetch around the reprojected position saw
    /// another surface ([`HistoryTest::blend`]).
    Footprint,
}

/// The previous frame's pixel whose history a current pixel may use, or why not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum History {
    /// Valid: the previous pixel, and the exact reprojected position (for filtered fetches).
    Valid {
        pixel: [u32; 2],
        screen: DVec2,
    },
    Rejected(Rejection),
}

impl History {
    pub fn is_valid(&self) -> bool {
        matches!(self, History::Valid { .. })
    }
}

/// The disocclusion test's tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistoryTest {
    /// Largest distance of the previous pixel's point from the current sample's tangent plane
    /// (with normals), or difference from the expected depth (without), as a share of the depth.
    pub depth_share: f64,
    /// Smallest cosine between the two normals (when both frames have normals).
    pub normal_cos: f32,
}

impl Default for HistoryTest {
    /// 1 % of the depth; normals within 25°.
    fn default() -> Self {
        HistoryTest { depth_share: 0.01, normal_cos: 25f32.to_radians().cos() }
    }
}

impl HistoryTest {
    /// For every pixel centre of the current frame: the previous pixel that holds valid history,
    /// or why there is none. Both frames have the same size.
    pub fn history(&self, current: &Camera, cur: &Surfaces, previous: &Camera, prev: &Surfaces) -> Vec<History> {
        let (w, h) = (cur.width, cur.height);
        assert_eq!((prev.width, prev.height), (w, h), "history: frames of different sizes");
        let n = w as usize * h as usize;
        assert!(cur.depth.len() == n && prev.depth.len() == n, "history: one depth a pixel");
        let (pc, pp) = (Pinhole::new(current, w, h), Pinhole::new(previous, w, h));
        (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| self.pixel(&pc, cur, &pp, prev, x, y)).collect()
    }

    /// What the blend keeps, pixel by pixel: [`HistoryTest::history`]'s verdict, and where the
    /// camera moved (any change of it, as the renderer decides it) every tap of the 4×4
    /// Catmull-Rom fetch around the reprojected position (clamped to the screen) must pass the
    /// same test, else [`Rejection::Footprint`]: a pixel near an edge mixes surfaces that move
    /// apart, and its history resampled through one of them is wrong. (The pass also drops, in
    /// motion, pixels whose first hit continues a mirror or refracted ray; surfaces here carry
    /// no materials' optics, so that rule is not modelled.)
    pub fn blend(&self, current: &Camera, cur: &Surfaces, previous: &Camera, prev: &Surfaces) -> Vec<History> {
        let (w, h) = (cur.width, cur.height);
        let (pc, pp) = (Pinhole::new(current, w, h), Pinhole::new(previous, w, h));
        let mut verdict = self.history(current, cur, previous, prev);
        if current == previous {
            return verdict;
        }
        for (i, v) in verdict.iter_mut().enumerate() {
            let History::Valid { screen, .. } = *v else { continue };
            let (x, y) = (i as u32 % w, i as u32 / w);
            let t0 = (screen - 0.5).floor();
            let tap = |k: i32, lo: f64, n: u32| (lo as i64 + i64::from(k)).clamp(0, i64::from(n) - 1) as u32;
            let taps = (-1..3).flat_map(|b| (-1..3).map(move |a| (a, b)));
            if taps.into_iter().any(|(a, b)| {
                let t = [tap(a, t0.x, w), tap(b, t0.y, h)];
                self.same_surface(&pc, cur, &pp, prev, [x, y], t).is_err()
            }) {
                *v = History::Rejected(Rejection::Footprint);
            }
        }
        verdict
    }

    fn pixel(&self, pc: &Pinhole, cur: &Surfaces, pp: &Pinhole, prev: &Surfaces, x: u32, y: u32) -> History {
        let i = (y * cur.width + x) as usize;
        let Some(r) = reproject_sample(pc, pp, pixel_centre(x, y), cur.depth[i]) else {
            return History::Rejected(Rejection::Behind);
        };
        let (px, py) = (r.screen.x.floor(), r.screen.y.floor());
        if !(px >= 0.0 && py >= 0.0 && px < f64::from(cur.width) && py < f64::from(cur.height)) {
            return History::Rejected(Rejection::OffScreen);
        }
        let pixel = [px as u32, py as u32];
        match self.same_surface(pc, cur, pp, prev, [x, y], pixel) {
            Ok(()) => History::Valid { pixel, screen: r.screen },
            Err(why) => History::Rejected(why),
        }
    }

    /// Whether the previous frame's pixel `then` saw the surface the current pixel `now` shows.
    fn same_surface(
        &self,
        pc: &Pinhole,
        cur: &Surfaces,
        pp: &Pinhole,
        prev: &Surfaces,
        now: [u32; 2],
        then: [u32; 2],
    ) -> Result<(), Rejection> {
        let i = (now[1] * cur.width + now[0]) as usize;
        let j = (then[1] * cur.width + then[0]) as usize;
        let (depth, prev_depth) = (cur.depth[i], prev.depth[j]);
        match (is_hit(depth), is_hit(prev_depth)) {
            (false, false) => return Ok(()),
            (true, true) => {}
            _ => return Err(Rejection::HitMiss),
        }
        if let (Some(a), Some(b)) = (&cur.material, &prev.material) {
            if a[i] != b[j] {
                return Err(Rejection::Material);
            }
        }
        let cur_normal = cur.normal.as_ref().map(|n| n[i]);
        if let (Some(a), Some(b)) = (cur_normal, &prev.normal) {
            if a.dot(b[j]) < self.normal_cos {
                return Err(Rejection::Normal);
            }
        }
        let d = f64::from(depth);
        let centre = pixel_centre(now[0], now[1]);
        let off = match cur_normal {
            Some(n) => {
                let p = pc.point(centre, d);
                let q = pp.point(pixel_centre(then[0], then[1]), f64::from(prev_depth));
                n.as_dvec3().dot(q - p).abs()
            }
            None => {
                let expected = reproject_sample(pc, pp, centre, depth).map_or(f64::INFINITY, |r| r.depth);
                (f64::from(prev_depth) - expected).abs()
            }
        };
        if off > self.depth_share * d {
            return Err(Rejection::Depth);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_inverts_point() {
        let c =
            Camera { eye: Vec3::new(1.0, 2.0, 3.0), target: Vec3::new(0.5, 0.0, -1.0), up: Vec3::Y, fov_y_deg: 50.0 };
        let p = Pinhole::new(&c, 640, 360);
        for s in [DVec2::new(0.5, 0.5), DVec2::new(320.0, 180.0), DVec2::new(639.5, 12.25)] {
            let r = p.project(p.point(s, 7.5)).unwrap();
            assert!((r.screen - s).length() < 1e-9 && (r.depth - 7.5).abs() < 1e-9, "{r:?}");
        }
        assert!(p.project(p.eye - p.forward).is_none(), "behind the camera");
        // The centre of the screen looks along forward.
        assert!((p.direction(DVec2::new(320.0, 180.0)) - p.forward).length() < 1e-12);
    }

    #[test]
    fn the_blend_keeps_history_only_where_its_whole_fetch_saw_the_surface() {
        // A plane at z = 0 with two materials meeting at previous-screen column 32, and a camera
        // sliding 3.25 px to the right: the current pixel x was at x + 3.75, whose fetch taps
        // the previous columns x + 2 … x + 5.
        let (w, h, dist) = (64u32, 8u32, 4.0f64);
        let previous = Camera { eye: Vec3::new(0.0, 0.0, 4.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 45.0 };
        let p = Pinhole::new(&previous, w, h);
        let shift = Vec3::new((3.25 * 2.0 * p.right.length() * dist / f64::from(w)) as f32, 0.0, 0.0);
        let current = Camera { eye: previous.eye + shift, target: previous.target + shift, ..previous.clone() };
        let surfaces = |cam: &Camera, columns: f64| {
            let c = Pinhole::new(cam, w, h);
            let pixels = (0..h).flat_map(|y| (0..w).map(move |x| (x, y)));
            Surfaces {
                width: w,
                height: h,
                depth: pixels.clone().map(|(x, y)| (dist * c.direction(pixel_centre(x, y)).length()) as f32).collect(),
                normal: Some(vec![Vec3::Z; (w * h) as usize]),
                material: Some(pixels.map(|(x, _)| u32::from(f64::from(x) + columns >= 32.0)).collect()),
            }
        };
        let (prev, cur) = (surfaces(&previous, 0.5), surfaces(&current, 3.75));
        let test = HistoryTest::default();
        let blend = test.blend(&current, &cur, &previous, &prev);
        for (x, v) in blend.iter().take(w as usize).enumerate() {
            let want = match x {
                27..=29 => History::Rejected(Rejection::Footprint),
                61.. => History::Rejected(Rejection::OffScreen),
                _ => History::Valid { pixel: [x as u32 + 3, 0], screen: DVec2::ZERO },
            };
            let got = match *v {
                History::Valid { pixel, .. } => History::Valid { pixel, screen: DVec2::ZERO },
                r => r,
            };
            assert_eq!(got, want, "column {x}");
        }
        // A still camera keeps what the centre's test keeps, edge or not (the 3.25 px slide above
        // drops three columns; the same camera drops none).
        assert_eq!(test.blend(&previous, &prev, &previous, &prev), test.history(&previous, &prev, &previous, &prev));
    }

    /// A camera sliding parallel to a plane by exactly three pixels' width at the plane's depth:
    /// every pixel centre reprojects onto the centre three pixels over, exactly but for the f32
    /// depth it is given (a relative 6e-8, which moves a point by about 1e-6 px here).
    #[test]
    fn translation_over_a_plane_reprojects_by_whole_pixels() {
        let (w, h, dist) = (64u32, 48u32, 4.0f64);
        let previous = Camera { eye: Vec3::new(0.0, 0.0, 4.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 45.0 };
        let p = Pinhole::new(&previous, w, h);
        // One pixel at the plane z = 0 spans 2 |right| dist / w.
        let step = 3.0 * 2.0 * p.right.length() * dist / f64::from(w);
        let shift = Vec3::new(step as f32, 0.0, 0.0);
        let current = Camera { eye: previous.eye + shift, target: previous.target + shift, ..previous.clone() };
        let c = Pinhole::new(&current, w, h);
        let mut worst = 0.0f64;
        for (x, y) in (0..h).flat_map(|y| (0..w).map(move |x| (x, y))) {
            let s = pixel_centre(x, y);
            // Along the ray to z = 0: the direction's forward component is 1.
            let depth = (dist * c.direction(s).length()) as f32;
            let r = reproject_sample(&c, &p, s, depth).expect("in front of the previous camera");
            let want = pixel_centre(x + 3, y);
            worst = worst.max((r.screen - want).abs().max_element());
        }
        // The f32 shift of the eye rounds too (to about 1e-7 of itself); measured: 2e-7 px.
        assert!(worst < 1e-5, "a pixel centre reprojects {worst} px off its neighbour three over");
    }

    /// The shader's encoding, in Rust.
    fn encode(n: Vec3) -> [f32; 2] {
        let l1 = n.x.abs() + n.y.abs() + n.z.abs();
        let (x, y) = (n.x / l1, n.y / l1);
        if n.z < 0.0 {
            let s = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
            [(1.0 - y.abs()) * s(x), (1.0 - x.abs()) * s(y)]
        } else {
            [x, y]
        }
    }

    #[test]
    fn octahedral_round_trip() {
        for n in [Vec3::X, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z, Vec3::new(0.3, -0.5, -0.8), Vec3::new(-0.7, 0.1, 0.2)] {
            let n = n.normalize();
            assert!((decode_octahedral(encode(n)) - n).length() < 1e-6, "{n}");
        }
    }
}
