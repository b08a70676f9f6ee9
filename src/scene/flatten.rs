//! Flattens a scene's instances into world-space triangles, the form both trace back-ends and the
//! shading code read. Transforms are composed in f64 and made relative to the camera's eye before
//! they are rounded to f32, so a scene far from the origin keeps its precision where it is seen.

use super::Scene;
use crate::layout::{TRI_HAS_COLORS, TRI_HAS_TANGENTS, TRI_HAS_UV1, TRI_MASKED};
use glam::{DMat4, DVec3, Vec2, Vec3, Vec4};

/// An emissive world triangle with its share of the scene's emitted power.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldLight {
    pub triangle: u32,
    pub area: f32,
    pub cdf_start: f32,
    pub cdf_end: f32,
}

/// World triangles in camera-relative coordinates (the eye is at the origin).
#[derive(Clone, Debug, Default)]
pub struct WorldGeometry {
    pub triangles: Vec<[Vec3; 3]>,
    pub normals: Vec<[Vec3; 3]>,
    pub material: Vec<u32>,
    /// Texture coordinates of each world triangle's vertices (zero for a mesh without uvs).
    pub uvs: Vec<[Vec2; 3]>,
    /// The second uv set (TEXCOORD_1) per world triangle; empty when no mesh has one.
    pub uvs1: Vec<[Vec2; 3]>,
    /// Vertex colours per world triangle (white for a mesh without); empty when no mesh has any.
    pub colors: Vec<[Vec4; 3]>,
    /// Camera-relative tangents (xyz, w = bitangent sign) per world triangle ((0, 0, 0, 1) for a
    /// mesh without); empty when no mesh has any.
    pub tangents: Vec<[Vec4; 3]>,
    /// Per world triangle: `TRI_*` flags (layout.rs): which optional data it has, and whether
    /// its material is alpha-masked (the trace back-ends test those).
    pub flags: Vec<u32>,
    pub lights: Vec<WorldLight>,
    /// Index of each instance's first world triangle (instances flatten in order).
    pub instance_first: Vec<u32>,
    /// Each instance's object-to-camera-relative transform, composed in f64.
    pub instance_transform: Vec<DMat4>,
    /// The world position that the origin of these coordinates stands for.
    pub origin: DVec3,
}

impl WorldGeometry {
    pub fn from_scene(scene: &Scene) -> WorldGeometry {
        let origin = scene.camera.eye.as_dvec3();
        let to_camera = DMat4::from_translation(-origin);
        let mut geo = WorldGeometry { origin, ..Default::default() };
        let placed = |f: &dyn Fn(&super::Mesh) -> bool| {
            scene.instances.iter().any(|i| scene.meshes.get(i.mesh as usize).is_some_and(f))
        };
        let (any_uv1, any_color, any_tangent) =
            (placed(&|m| !m.uvs1.is_empty()), placed(&|m| !m.colors.is_empty()), placed(&|m| !m.tangents.is_empty()));
        for inst in &scene.instances {
            let mesh = &scene.meshes[inst.mesh as usize];
            let m = to_camera * inst.transform.as_dmat4();
            let normal_m = m.inverse().transpose();
            let mesh_flags = (if mesh.colors.is_empty() { 0 } else { TRI_HAS_COLORS })
                | (if mesh.tangents.is_empty() { 0 } else { TRI_HAS_TANGENTS })
                | (if mesh.uvs1.is_empty() { 0 } else { TRI_HAS_UV1 });
            geo.instance_first.push(geo.triangles.len() as u32);
            geo.instance_transform.push(m);
            for tri in &mesh.indices {
                let p = tri.map(|i| m.transform_point3(mesh.positions[i as usize].as_dvec3()));
                let geometric = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
                let n = tri.map(|i| match mesh.normals.get(i as usize) {
                    Some(n) => normal_m.transform_vector3(n.as_dvec3()).normalize_or_zero(),
                    None => geometric,
                });
                geo.triangles.push(p.map(|v| v.as_vec3()));
                geo.normals.push(n.map(|v| v.as_vec3()));
                geo.material.push(mesh.material);
                let masked = scene.materials.get(mesh.material as usize).is_some_and(|m| m.is_masked());
                geo.flags.push(mesh_flags | if masked { TRI_MASKED } else { 0 });
                geo.uvs.push(tri.map(|i| mesh.uvs.get(i as usize).copied().unwrap_or(Vec2::ZERO)));
                if any_uv1 {
                    geo.uvs1.push(tri.map(|i| mesh.uvs1.get(i as usize).copied().unwrap_or(Vec2::ZERO)));
                }
                if any_color {
                    geo.colors.push(tri.map(|i| mesh.colors.get(i as usize).copied().unwrap_or(Vec4::ONE)));
                }
                if any_tangent {
                    geo.tangents.push(tri.map(|i| match mesh.tangents.get(i as usize) {
                        Some(t) => {
                            let v = m.transform_vector3(t.truncate().as_dvec3()).normalize_or_zero().as_vec3();
                            // A mirroring transform flips the bitangent's handedness.
                            let sign = if m.determinant() < 0.0 { -t.w } else { t.w };
                            v.extend(if sign < 0.0 { -1.0 } else { 1.0 })
                        }
                        None => Vec4::new(0.0, 0.0, 0.0, 1.0),
                    }));
                }
            }
        }
        geo.lights = collect_lights(scene, &geo);
        geo
    }

    /// The eye position in these coordinates (not exactly zero only through f32 rounding).
    pub fn to_local(&self, world: Vec3) -> Vec3 {
        (world.as_dvec3() - self.origin).as_vec3()
    }
}

fn collect_lights(scene: &Scene, geo: &WorldGeometry) -> Vec<WorldLight> {
    let mut lights = Vec::new();
    let mut powers = Vec::new();
    for (t, tri) in geo.triangles.iter().enumerate() {
        let mat = &scene.materials[geo.material[t] as usize];
        if !mat.is_emissive() {
            continue;
        }
        // In f64: the f32 length squares the cross product (~edge⁴) and overflows for edges
        // beyond ~4e9 (area = inf, pdf = 0) or underflows below ~1e-10.
        let [a, b, c] = tri.map(|v| v.as_dvec3());
        let area = (0.5 * (b - a).cross(c - a).length()) as f32;
        if area <= 0.0 {
            continue; // a degenerate emitter carries no power and cannot be sampled
        }
        let luminance = mat.emittance.dot(Vec3::new(0.2126, 0.7152, 0.0722)).max(1e-12);
        let texture = mat.emissive_texture.map_or(1.0, |r| emissive_weight(scene, geo, t, &r));
        let sides = if mat.double_sided { 2.0 } else { 1.0 };
        powers.push(f64::from(luminance) * f64::from(area) * texture * sides);
        lights.push(WorldLight { triangle: t as u32, area, cdf_start: 0.0, cdf_end: 0.0 });
    }
    let total: f64 = powers.iter().sum();
    let mut acc = 0.0f64;
    for (light, power) in lights.iter_mut().zip(&powers) {
        light.cdf_start = (acc / total) as f32;
        acc += power;
        light.cdf_end = (acc / total) as f32;
    }
    if let Some(last) = lights.last_mut() {
        last.cdf_end = 1.0; // exact, so every stratum finds a light
    }
    lights
}

fn srgb_to_linear(c: u8) -> f64 {
    let c = f64::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The texel of `tex` nearest to `uv` under `wrap` (s, t).
fn texel(tex: &super::Texture, uv: Vec2, sampler: &super::SamplerDesc) -> [u8; 4] {
    use super::Wrap;
    let wrap = |x: f32, mode: Wrap| -> f32 {
        match mode {
            Wrap::Repeat => x - x.floor(),
            Wrap::ClampToEdge => x.clamp(0.0, 1.0),
            Wrap::MirroredRepeat => {
                let f = x.rem_euclid(2.0);
                if f > 1.0 {
                    2.0 - f
                } else {
                    f
                }
            }
        }
    };
    let (u, v) = (wrap(uv.x, sampler.wrap_s), wrap(uv.y, sampler.wrap_t));
    let x = ((u * tex.width as f32) as u32).min(tex.width - 1);
    let y = ((v * tex.height as f32) as u32).min(tex.height - 1);
    let at = (y as usize * tex.width as usize + x as usize) * 4;
    tex.rgba8.get(at..at + 4).map_or([255; 4], |p| [p[0], p[1], p[2], p[3]])
}

/// How much of its emission factor an emissive-textured triangle emits, for choosing lights by
/// power: the texture's mean luminance at its corners and centroid, at least 2 % of 1 (so a
/// triangle whose bright texels fall between those points can still be chosen). The shading
/// itself reads the texture at each light point, so this only steers the choice.
fn emissive_weight(scene: &Scene, geo: &WorldGeometry, t: usize, r: &super::TextureRef) -> f64 {
    let Some(tex) = scene.textures.get(r.texture as usize) else { return 1.0 };
    let uvs = if r.tex_coord == 1 { geo.uvs1.get(t) } else { geo.uvs.get(t) };
    let Some(uv) = uvs else { return 1.0 };
    let centroid = (uv[0] + uv[1] + uv[2]) / 3.0;
    let points = [uv[0], uv[1], uv[2], centroid];
    let sum: f64 = points
        .iter()
        .map(|&p| {
            let c = texel(tex, r.apply(p), &r.sampler);
            0.2126 * srgb_to_linear(c[0]) + 0.7152 * srgb_to_linear(c[1]) + 0.0722 * srgb_to_linear(c[2])
        })
        .sum();
    (sum / points.len() as f64).max(0.02)
}
