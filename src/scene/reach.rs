//! Do the file's own lights reach what the camera sees? `--lights auto` asks before it trusts a
//! file's lights: an emitter can sit inside a closed, opaque shell (a lantern's candle) or far
//! from the view, and the frame is then black outside the emitter itself, which the exposure
//! meter (it ignores occlusion) cannot see.
//!
//! The probe is a host-side direct-lighting estimate on a [`GRID_X`]×[`GRID_Y`] pinhole grid
//! through the scene's camera (16:9 wide, so a landscape frame's sides are in it), traced with
//! the compute back-end's CPU BVH: at each camera hit, the file's punctual lights and
//! [`GROUP_SAMPLES`] points of each emissive instance (stratified over its power, as the
//! shader's light pattern is, so a small lamp beside a bright enclosed one is not skipped) with a
//! shadow ray each, times the hit's albedo / π, plus its emission; a miss shows the background.
//! Mirrors, metals and glass are followed [`MAX_HOPS`] deep (reflected, and straight through
//! glass), a pixel taking the brightest of what its hops see. Each pixel is exposed as the frame
//! will be and put through the display curve; the share of pixels with a channel above
//! [`BLACK_LEVEL`] is the lights' reach.
//!
//! It leans towards lit, so that a frame the file lights is not relit: alpha-masked triangles are
//! left out of its tree (rays pass every cut-out), textures are ignored (albedo and emission
//! from their factors), metals count as diffuse of their base colour as well as mirrors, and
//! what a hop sees is not weighted by reflectance or Fresnel. What it cannot see is light that
//! reaches a surface only through glass or a mirror (the renderer's shadow rays do not either).

use super::{PunctualKind, Scene, WorldGeometry, WorldLight};
use crate::accel::bvh::{self, Traverse};
use crate::layout::TRI_MASKED;
use crate::oracles::cover::ScreenCamera;
use glam::Vec3;
use rayon::prelude::*;

/// Probe rays across and down (the camera's vertical field of view, 16:9 wide).
pub const GRID_X: u32 = 56;
pub const GRID_Y: u32 = 32;
/// Points each group of emitters gets per camera hit (shade.glsl's stratified pattern within it).
pub const GROUP_SAMPLES: u32 = 8;
/// Most emitter groups: one per emissive instance, consecutive instances merged beyond this.
pub const MAX_GROUPS: usize = 32;
/// Reflections and refractions a camera ray follows.
pub const MAX_HOPS: u32 = 3;
/// A display value at or under which a channel counts as black: 2 % of white, about where sRGB's
/// tone curve leaves what a monitor shows as black (the frame check's level too).
pub const BLACK_LEVEL: f32 = 5.0 / 255.0;
/// The reach under which `--lights auto` adds the rig: under 1 % of the view lit is a black frame.
pub const MIN_REACH: f64 = 0.01;

/// The share of the camera's view (0..=1) that the scene's lights as they are now light above
/// black, at `exposure`.
pub fn own_light_reach(scene: &Scene, exposure: f32) -> f64 {
    let geo = WorldGeometry::from_scene(scene);
    let opaque: Vec<u32> =
        (0..geo.triangles.len() as u32).filter(|&t| geo.flags[t as usize] & TRI_MASKED == 0).collect();
    let tris: Vec<[Vec3; 3]> = opaque.iter().map(|&t| geo.triangles[t as usize]).collect();
    let tree = bvh::build(&tris);
    let probe = Probe { scene, geo: &geo, tree: &tree, tris: &tris, opaque: &opaque, groups: emitter_groups(&geo) };
    let cam = ScreenCamera::of(&scene.camera, geo.to_local(scene.camera.eye), GRID_X, GRID_Y);
    let lit: usize = (0..GRID_Y)
        .into_par_iter()
        .map(|y| {
            let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / GRID_Y as f32;
            (0..GRID_X)
                .filter(|&x| {
                    let ndc_x = 2.0 * (x as f32 + 0.5) / GRID_X as f32 - 1.0;
                    let radiance = probe.radiance(cam.eye, cam.forward + ndc_x * cam.right + ndc_y * cam.up, MAX_HOPS);
                    crate::tonemap::display(radiance.max_element(), exposure) > BLACK_LEVEL
                })
                .count()
        })
        .sum();
    lit as f64 / f64::from(GRID_X * GRID_Y)
}

/// Ranges of `geo.lights` (in triangle order, so each instance's emitters are consecutive): one
/// per emissive instance, merged into at most [`MAX_GROUPS`].
fn emitter_groups(geo: &WorldGeometry) -> Vec<std::ops::Range<usize>> {
    let lights = &geo.lights;
    let at = |tri: u32| lights.partition_point(|l| l.triangle < tri);
    let mut ends: Vec<usize> = geo.instance_first.iter().skip(1).map(|&t| at(t)).collect();
    ends.push(lights.len());
    let mut groups = Vec::new();
    let mut start = 0;
    for end in ends {
        if end > start {
            groups.push(start..end);
        }
        start = start.max(end);
    }
    let per = groups.len().div_ceil(MAX_GROUPS).max(1);
    groups.chunks(per).map(|c| c[0].start..c[c.len() - 1].end).collect()
}

struct Probe<'a> {
    scene: &'a Scene,
    geo: &'a WorldGeometry,
    tree: &'a bvh::Bvh,
    /// The opaque triangles the tree holds, and their indices in `geo`.
    tris: &'a [[Vec3; 3]],
    opaque: &'a [u32],
    groups: Vec<std::ops::Range<usize>>,
}

impl Probe<'_> {
    /// The radiance seen along a ray: emission and direct light × albedo / π at its hit, or the
    /// background; the brightest of that and what `hops` more reflections and refractions see.
    fn radiance(&self, eye: Vec3, dir: Vec3, hops: u32) -> Vec3 {
        let Some(hit) = self.tree.intersect(self.tris, eye, dir, f32::INFINITY) else {
            return self.scene.background;
        };
        let t = self.opaque[hit.triangle as usize] as usize;
        let mat = &self.scene.materials[self.geo.material[t] as usize];
        let [a, b, c] = self.geo.triangles[t];
        let mut n = (b - a).cross(c - a).normalize_or_zero();
        if n.dot(dir) > 0.0 {
            n = -n;
        }
        // shade.glsl's emit_cos, from the interpolated vertex normal.
        let [n0, n1, n2] = self.geo.normals[t];
        let nv = n0 * (1.0 - hit.bary.x - hit.bary.y) + n1 * hit.bary.x + n2 * hit.bary.y;
        let nv = if nv.length_squared() > 0.0 { nv } else { n };
        let emits = mat.double_sided || nv.dot(dir) < 0.0;
        let p = eye + dir * hit.t;
        let off = n * offset(&self.geo.triangles[t]);
        let mut out = if emits { mat.emittance } else { Vec3::ZERO };
        out += mat.base_color / std::f32::consts::PI * self.irradiance(p + off, n);
        if hops > 0 && (mat.reflectance > 0.0 || mat.transparency > 0.0) {
            let mirror = dir - 2.0 * dir.dot(n) * n;
            out = out.max(self.radiance(p + off, mirror, hops - 1));
        }
        if hops > 0 && mat.transparency > 0.0 {
            out = out.max(self.radiance(p - off, dir, hops - 1));
        }
        out
    }

    /// Irradiance at `origin` (normal `n`) from the scene's lights, shadowed.
    fn irradiance(&self, origin: Vec3, n: Vec3) -> Vec3 {
        let mut e = Vec3::ZERO;
        for light in &self.scene.punctual_lights {
            let (to_light, tmax, falloff) = match light.kind {
                PunctualKind::Directional { direction } => (-direction.normalize_or_zero(), f32::INFINITY, 1.0),
                PunctualKind::Point { position } => {
                    let w = self.geo.to_local(position) - origin;
                    let d2 = w.length_squared().max(1e-12);
                    (w, 1.0, light.range_window(f64::from(d2.sqrt())) as f32 / d2)
                }
            };
            let cos = n.dot(to_light.normalize_or_zero());
            if cos > 0.0 && !self.tree.occluded(self.tris, origin, to_light, tmax) {
                e += light.power() * falloff * cos;
            }
        }
        self.groups.iter().fold(e, |e, g| e + self.emitted(&self.geo.lights[g.clone()], origin, n))
    }

    /// One emitter group's part of [`Probe::irradiance`]: shade.glsl's stratified light points
    /// over the group's share of the power CDF.
    fn emitted(&self, lights: &[WorldLight], origin: Vec3, n: Vec3) -> Vec3 {
        let (lo, hi) = (lights[0].cdf_start, lights[lights.len() - 1].cdf_end);
        let group_share = hi - lo;
        if group_share <= 0.0 {
            return Vec3::ZERO;
        }
        let mut e = Vec3::ZERO;
        for k in 0..GROUP_SAMPLES {
            let u = lo + group_share * (k as f32 + 0.5) / GROUP_SAMPLES as f32;
            let v = (0.5 + k as f32 * 0.618_034).fract();
            let light = &lights[lights.partition_point(|l| l.cdf_end <= u).min(lights.len() - 1)];
            let share = light.cdf_end - light.cdf_start;
            if share <= 0.0 {
                continue;
            }
            let su = ((u - light.cdf_start) / share).clamp(0.0, 1.0).sqrt();
            let t = light.triangle as usize;
            let [a, b, c] = self.geo.triangles[t];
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
            let target = y - wi * offset(&self.geo.triangles[t]);
            if self.tree.occluded(self.tris, origin, target - origin, 1.0) {
                continue;
            }
            // The light's pdf within the group: its share of the group's power over its area.
            let pdf = share / group_share / light.area;
            e += mat.emittance * (cos_x * cos_l / (d2 * pdf * GROUP_SAMPLES as f32));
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
    use crate::scene::{cornell_box, uv_sphere, AlphaMode, Camera, Instance, Material, Mesh, PunctualLight};

    fn emitter(radiance: f32) -> Material {
        Material { emittance: Vec3::splat(radiance), ..Material::diffuse("emitter", Vec3::ZERO) }
    }

    /// Meshes (mesh i with material i) seen from 4 away on +z, on a black background.
    fn scene(meshes: Vec<Mesh>, materials: Vec<Material>) -> Scene {
        Scene {
            name: "probe".into(),
            instances: (0..meshes.len() as u32)
                .map(|mesh| Instance { mesh, transform: glam::Mat4::IDENTITY })
                .collect(),
            meshes,
            materials,
            camera: Camera { eye: Vec3::new(0.0, 0.0, 4.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 40.0 },
            background: Vec3::ZERO,
            punctual_lights: Vec::new(),
            textures: Vec::new(),
            sky: None,
        }
    }

    /// A candle (an emitter of radiance 20, radius 0.2) inside a closed diffuse shell of radius
    /// 1 (material 1); `shell` false leaves the candle alone in the dark.
    fn lantern(shell: bool) -> Scene {
        let mut candle = uv_sphere("candle", 8, 12, 0);
        candle.positions.iter_mut().for_each(|p| *p *= 0.2);
        let meshes = if shell { vec![candle, uv_sphere("shell", 16, 24, 1)] } else { vec![candle] };
        scene(meshes, vec![emitter(20.0), Material::diffuse("shell", Vec3::splat(0.8))])
    }

    /// A 4×4 ground at y = -1 facing up (material 0), under a sun straight down.
    fn sunlit_ground() -> Scene {
        let ground = Mesh {
            name: "ground".into(),
            positions: vec![
                Vec3::new(-2.0, -1.0, -2.0),
                Vec3::new(2.0, -1.0, -2.0),
                Vec3::new(2.0, -1.0, 2.0),
                Vec3::new(-2.0, -1.0, 2.0),
            ],
            normals: vec![Vec3::Y; 4],
            indices: vec![[0, 2, 1], [0, 3, 2]],
            ..Default::default()
        };
        let mut s = scene(vec![ground], vec![Material::diffuse("ground", Vec3::splat(0.5))]);
        s.camera = Camera { eye: Vec3::new(0.0, 1.0, 4.0), target: Vec3::new(0.0, -1.0, 0.0), ..s.camera };
        s.punctual_lights.push(PunctualLight::directional(Vec3::NEG_Y, Vec3::ONE, 3.0));
        s
    }

    /// `mesh` placed as a second instance with material 1.
    fn with(mut s: Scene, mut mesh: Mesh, material: Material) -> Scene {
        mesh.material = s.materials.len() as u32;
        s.materials.push(material);
        s.meshes.push(mesh);
        s.instances.push(Instance { mesh: s.meshes.len() as u32 - 1, transform: glam::Mat4::IDENTITY });
        s
    }

    #[test]
    fn an_enclosed_emitter_reaches_nothing_and_a_lit_room_most_of_the_view() {
        assert_eq!(own_light_reach(&lantern(true), 1.0), 0.0);
        // The bare candle: the pixels that see it, π·0.2² over the 16:9 view's
        // (2·4·tan 20°)² · 1.75, 0.85 % (15 of the 1792 probes; a pixel either way on the rim).
        let bare = own_light_reach(&lantern(false), 1.0);
        assert!((0.006..0.012).contains(&bare), "bare candle reach {bare}");
        // The Cornell box under its ceiling light: its frame at 128² (square) has 65 % of its
        // pixels above the black level (the ceiling, which the downward light does not face, is
        // under it); the 16:9 probe also sees the dark outside of the box beside it: 37 %.
        let cornell = own_light_reach(&cornell_box(), 1.0);
        assert!((0.3..0.45).contains(&cornell), "Cornell box reach {cornell}");
    }

    #[test]
    fn a_point_light_reaches_through_nothing_opaque() {
        let mut s = lantern(true);
        s.meshes[0] = uv_sphere("nothing", 2, 3, 0);
        s.meshes[0].positions.iter_mut().for_each(|p| *p *= 1e-3);
        s.materials[0] = Material::diffuse("speck", Vec3::ZERO);
        // A point light outside the shell, behind the camera: the shell's front is lit.
        s.punctual_lights.push(PunctualLight::point(Vec3::new(0.0, 0.0, 6.0), Vec3::ONE, 50.0));
        assert!(own_light_reach(&s, 1.0) > 0.1);
        // Inside the shell it lights none of what the camera sees.
        s.punctual_lights[0].kind = PunctualKind::Point { position: Vec3::ZERO };
        assert_eq!(own_light_reach(&s, 1.0), 0.0);
    }

    #[test]
    fn a_double_sided_shell_facing_in_glows_outwards() {
        let mut s = lantern(false);
        let mut shell = uv_sphere("shell", 16, 24, 0);
        shell.normals.iter_mut().for_each(|n| *n = -*n);
        s.meshes[0] = shell;
        s.materials[0] = emitter(0.2);
        assert_eq!(own_light_reach(&s, 1.0), 0.0, "one-sided, its normals facing in");
        s.materials[0].double_sided = true;
        let reach = own_light_reach(&s, 1.0);
        assert!(reach > 0.1, "double-sided: {reach}");
    }

    #[test]
    fn cut_outs_and_glass_let_the_sun_through_and_the_view_out() {
        let open = own_light_reach(&sunlit_ground(), 1.0);
        assert!(open > 0.3, "the sunlit ground: {open}");
        // A canopy above the ground, every texel cut out; and a glass pane before the camera.
        let canopy = Mesh {
            name: "canopy".into(),
            positions: vec![
                Vec3::new(-9.0, 2.0, -9.0),
                Vec3::new(9.0, 2.0, -9.0),
                Vec3::new(9.0, 2.0, 9.0),
                Vec3::new(-9.0, 2.0, 9.0),
            ],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        };
        let cut = Material {
            alpha: 0.0,
            alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
            ..Material::diffuse("leaves", Vec3::ONE)
        };
        assert_eq!(own_light_reach(&with(sunlit_ground(), canopy, cut), 1.0), open, "under a cut-out canopy");
        let pane = Mesh {
            name: "pane".into(),
            positions: vec![
                Vec3::new(-9.0, -9.0, 3.0),
                Vec3::new(9.0, -9.0, 3.0),
                Vec3::new(9.0, 9.0, 3.0),
                Vec3::new(-9.0, 9.0, 3.0),
            ],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        };
        let glass = Material { transparency: 1.0, ..Material::diffuse("glass", Vec3::ONE) };
        let behind_glass = own_light_reach(&with(sunlit_ground(), pane, glass), 1.0);
        assert!(behind_glass >= open, "through a glass pane: {behind_glass} against {open}");
    }

    #[test]
    fn the_probe_exposes_as_the_frame_will() {
        use crate::scene::{apply_lighting_exposed, BackgroundChoice, LightsChoice};
        // A sun of 1e-4 lux: auto exposure brings it up to the rig's level, exposure 1 does not.
        let mut dim = sunlit_ground();
        dim.punctual_lights[0].intensity = 1e-4;
        let auto = apply_lighting_exposed(&mut dim.clone(), LightsChoice::Auto, BackgroundChoice::Auto, None);
        assert_eq!(auto.lights, "scene");
        let at_1 = apply_lighting_exposed(&mut dim, LightsChoice::Auto, BackgroundChoice::Auto, Some(1.0));
        assert_eq!((at_1.lights.as_str(), at_1.own_light_reach), ("scene + default rig", Some(0.0)));
    }

    #[test]
    fn a_small_lamp_beside_a_bright_enclosed_one_is_not_skipped() {
        // The enclosed candle holds 99.8 % of the power (radiance 2000 over 16 times the lamp's
        // area, against 50): one CDF over all emitters would give the lamp none of 16 samples.
        let mut s = lantern(true);
        s.materials[0] = emitter(2000.0);
        let mut lamp = uv_sphere("lamp", 8, 12, 0);
        lamp.positions.iter_mut().for_each(|p| *p = *p * 0.05 + Vec3::new(1.5, 0.0, 1.0));
        s = with(s, lamp, emitter(50.0));
        let reach = own_light_reach(&s, 1.0);
        assert!(reach > 0.03, "the shell lit by the small lamp: {reach}");
    }
}
