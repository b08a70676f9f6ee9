//! Do the file's own lights reach what the camera sees? `--lights auto` asks before it trusts a
//! file's lights: an emitter can sit inside a closed, opaque shell (a lantern's candle) or far
//! from the view, and the frame is then black outside the emitter itself, which the exposure
//! meter (it ignores occlusion) cannot see.
//!
//! The probe is a host-side direct-lighting estimate on a [`GRID`]×[`GRID`] pinhole grid through
//! the scene's camera, traced with the compute back-end's CPU BVH: at each primary hit, the file's
//! punctual lights and [`EMITTER_SAMPLES`] points of its emitters (stratified over their power, as
//! the shader's light pattern is) with a shadow ray each, times the hit's albedo / π, exposed as
//! auto exposure would expose the file's lights and put through the display curve. A hit on an
//! emitter shows its emission; a miss, the background. The share of probe pixels brighter than
//! [`BLACK_LEVEL`] is the lights' reach.
//!
//! Deliberately an upper bound where it can be one, so a frame the file lit is never relit: alpha
//! masks and textures are ignored (albedo and emission from their factors), metals count as
//! diffuse of their base colour. The renderer has no diffuse bounce light either, but it does
//! follow mirrors and glass, which the probe does not: a view lit only in a mirror counts as
//! unlit.

use super::{PunctualKind, Scene, WorldGeometry};
use crate::accel::bvh::{self, Traverse};
use crate::oracles::cover::ScreenCamera;
use glam::Vec3;

/// Probe rays a side (a square grid through the camera's vertical field of view).
pub const GRID: u32 = 32;
/// Emitter points a primary hit sums (the stratified pattern of shade.glsl's `light_point`).
pub const EMITTER_SAMPLES: u32 = 16;
/// A display value at or under which a pixel counts as black: 2 % of white, about where sRGB's
/// tone curve leaves what a monitor shows as black (the frame check's level too).
pub const BLACK_LEVEL: f32 = 5.0 / 255.0;
/// The reach under which `--lights auto` adds the rig: under 1 % of the view lit is a black frame.
pub const MIN_REACH: f64 = 0.01;

fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// The share of the camera's view (0..=1) that the scene's lights as they are now light above
/// black, at `exposure`.
pub fn own_light_reach(scene: &Scene, exposure: f32) -> f64 {
    let geo = WorldGeometry::from_scene(scene);
    let tree = bvh::build(&geo.triangles);
    let probe = Probe { scene, geo: &geo, tree: &tree };
    let cam = ScreenCamera::of(&scene.camera, geo.to_local(scene.camera.eye), GRID, GRID);
    let mut lit = 0usize;
    for y in 0..GRID {
        for x in 0..GRID {
            let ndc_x = 2.0 * (x as f32 + 0.5) / GRID as f32 - 1.0;
            let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / GRID as f32;
            let dir = cam.forward + ndc_x * cam.right + ndc_y * cam.up;
            let radiance = probe.radiance(cam.eye, dir);
            if crate::tonemap::display(radiance, exposure) > BLACK_LEVEL {
                lit += 1;
            }
        }
    }
    lit as f64 / f64::from(GRID * GRID)
}

struct Probe<'a> {
    scene: &'a Scene,
    geo: &'a WorldGeometry,
    tree: &'a bvh::Bvh,
}

impl Probe<'_> {
    /// The luminance seen along one primary ray: emission, direct light × albedo / π, or the
    /// background.
    fn radiance(&self, eye: Vec3, dir: Vec3) -> f32 {
        let tris = &self.geo.triangles;
        let Some(hit) = self.tree.intersect(tris, eye, dir, f32::INFINITY) else {
            return luminance(self.scene.background);
        };
        let t = hit.triangle as usize;
        let mat = &self.scene.materials[self.geo.material[t] as usize];
        let [a, b, c] = tris[t];
        let mut n = (b - a).cross(c - a).normalize_or_zero();
        if n.dot(dir) > 0.0 {
            n = -n;
        }
        // shade.glsl's emit_cos, from the interpolated vertex normal.
        let [n0, n1, n2] = self.geo.normals[t];
        let nv = n0 * (1.0 - hit.bary.x - hit.bary.y) + n1 * hit.bary.x + n2 * hit.bary.y;
        let nv = if nv.length_squared() > 0.0 { nv } else { n };
        let seen_side_emits = mat.double_sided || nv.dot(dir) < 0.0;
        let emitted = if seen_side_emits { luminance(mat.emittance) } else { 0.0 };
        let origin = eye + dir * hit.t + n * offset(&tris[t]);
        emitted + luminance(mat.base_color) / std::f32::consts::PI * self.irradiance(origin, n)
    }

    /// Luminance-weighted irradiance at `origin` (normal `n`) from the scene's lights, shadowed.
    fn irradiance(&self, origin: Vec3, n: Vec3) -> f32 {
        let tris = &self.geo.triangles;
        let mut e = 0.0;
        for light in &self.scene.punctual_lights {
            let power = luminance(light.power());
            let (to_light, tmax, falloff) = match light.kind {
                PunctualKind::Directional { direction } => (-direction.normalize_or_zero(), f32::INFINITY, 1.0),
                PunctualKind::Point { position } => {
                    let w = self.geo.to_local(position) - origin;
                    let d2 = w.length_squared().max(1e-12);
                    let window = light.range.map_or(1.0, |r| {
                        let x = d2.sqrt() / r;
                        (1.0 - x.powi(4)).clamp(0.0, 1.0).powi(2)
                    });
                    (w, 1.0, window / d2)
                }
            };
            let cos = n.dot(to_light.normalize_or_zero());
            if cos > 0.0 && !self.tree.occluded(tris, origin, to_light, tmax) {
                e += power * falloff * cos;
            }
        }
        e + self.emitted(origin, n)
    }

    /// The emitters' part of [`Probe::irradiance`]: shade.glsl's stratified light points.
    fn emitted(&self, origin: Vec3, n: Vec3) -> f32 {
        let (tris, lights) = (&self.geo.triangles, &self.geo.lights);
        if lights.is_empty() {
            return 0.0;
        }
        let mut e = 0.0;
        for k in 0..EMITTER_SAMPLES {
            let u = (k as f32 + 0.5) / EMITTER_SAMPLES as f32;
            let v = (0.5 + k as f32 * 0.618_034).fract();
            let light = &lights[lights.partition_point(|l| l.cdf_end <= u).min(lights.len() - 1)];
            let share = light.cdf_end - light.cdf_start;
            if share <= 0.0 {
                continue;
            }
            let su = ((u - light.cdf_start) / share).clamp(0.0, 1.0).sqrt();
            let t = light.triangle as usize;
            let [a, b, c] = tris[t];
            let y = (1.0 - su) * a + su * (1.0 - v) * b + su * v * c;
            let w = y - origin;
            let d2 = w.length_squared().max(1e-12);
            let wi = w / d2.sqrt();
            let mut nl = (b - a).cross(c - a).normalize_or_zero();
            if nl.dot(self.geo.normals[t][0]) < 0.0 {
                nl = -nl;
            }
            let mat = &self.scene.materials[self.geo.material[t] as usize];
            let cos_l = if mat.double_sided { nl.dot(wi).abs() } else { -nl.dot(wi) };
            let cos_x = n.dot(wi);
            if cos_x <= 0.0 || cos_l <= 0.0 {
                continue;
            }
            let target = y - wi * offset(&tris[t]);
            if self.tree.occluded(tris, origin, target - origin, 1.0) {
                continue;
            }
            let le = luminance(mat.emittance);
            let pdf = share / light.area;
            e += le * cos_x * cos_l / (d2 * pdf * EMITTER_SAMPLES as f32);
        }
        e
    }
}

/// How far a ray leaving a triangle starts off it: a few ulps of its largest coordinate.
fn offset(tri: &[Vec3; 3]) -> f32 {
    let scale = tri.iter().map(|p| p.abs().max_element()).fold(0.0, f32::max);
    (scale * 1e-5).max(1e-6)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{cornell_box, uv_sphere, Camera, Instance, Material};

    /// A lantern: a candle (an emitter of radiance 20, radius 0.2) inside a closed diffuse shell
    /// of radius 1, seen from 4 away; `shell` false leaves the candle alone in the dark.
    fn lantern(shell: bool) -> Scene {
        let mut candle = uv_sphere("candle", 8, 12, 1);
        candle.positions.iter_mut().for_each(|p| *p *= 0.2);
        let mut emitter = Material::diffuse("candle", Vec3::ZERO);
        emitter.emittance = Vec3::splat(20.0);
        let meshes = if shell { vec![uv_sphere("shell", 16, 24, 0), candle] } else { vec![candle] };
        Scene {
            name: "lantern".into(),
            instances: (0..meshes.len() as u32)
                .map(|mesh| Instance { mesh, transform: glam::Mat4::IDENTITY })
                .collect(),
            meshes,
            materials: vec![Material::diffuse("shell", Vec3::splat(0.8)), emitter],
            camera: Camera { eye: Vec3::new(0.0, 0.0, 4.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 40.0 },
            background: Vec3::ZERO,
            punctual_lights: Vec::new(),
            textures: Vec::new(),
            sky: None,
        }
    }

    #[test]
    fn an_enclosed_emitter_reaches_nothing_and_a_lit_room_most_of_the_view() {
        assert_eq!(own_light_reach(&lantern(true), 1.0), 0.0);
        // The bare candle: the pixels that see it, π·0.2² over the view's (2·4·tan 20°)², 1.5 %
        // (16 of the 1024 probes; a pixel more or less either way on the disc's rim).
        let bare = own_light_reach(&lantern(false), 1.0);
        assert!((0.012..0.02).contains(&bare), "bare candle reach {bare}");
        // The Cornell box under its ceiling light: 62 % (its rendered frame at 128² has 65 % of
        // its pixels above the black level: the ceiling, which the downward light does not
        // face, is under it in both).
        let cornell = own_light_reach(&cornell_box(), 1.0);
        assert!((0.55..0.7).contains(&cornell), "Cornell box reach {cornell}");
    }

    #[test]
    fn a_point_light_reaches_through_a_gap_and_not_through_a_wall() {
        use crate::scene::{PunctualKind, PunctualLight};
        let mut s = lantern(true);
        s.meshes.truncate(1);
        s.instances.truncate(1);
        // A point light outside the shell, behind the camera: the shell's front is lit.
        s.punctual_lights.push(PunctualLight {
            kind: PunctualKind::Point { position: Vec3::new(0.0, 0.0, 6.0) },
            color: Vec3::ONE,
            intensity: 50.0,
            range: None,
        });
        assert!(own_light_reach(&s, 1.0) > 0.15);
        // Inside the shell it lights none of what the camera sees.
        s.punctual_lights[0].kind = PunctualKind::Point { position: Vec3::ZERO };
        assert_eq!(own_light_reach(&s, 1.0), 0.0);
    }
}
