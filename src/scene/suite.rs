//! The bench suite's scenes: the Cornell box and the checkerboard, and three scenes
//! built to defeat adaptive sampling, each small enough to render on lavapipe at 512² in seconds.
//!
//! - [`thin_scene`] (`thin`): the Cornell box without its blocks, with dark wires (horizontal,
//!   hanging, diagonal) and a fence of slats whose projected widths at 512² run from 0.25 to 4
//!   pixels ([`thin_features`] lists each with its width). Thinner than level 0's spacing
//!   (h₀ = 2 px at L = 3, S = 2), a feature can fall between coarse samples and never be
//!   refined.
//! - [`stripes_scene`] (`stripes`): a plane leaning back 55° under an overhead light, covered in
//!   a stripe texture (5 mm stripes: vertical on the left half, horizontal on the right), about
//!   2 px wide at the bottom of a 512² frame and 0.6 px (vertical) / 0.2 px (horizontal) at the
//!   top. Coarse levels sample the texture with a wider ray cone (a blurrier mip), so their
//!   contrast underestimates the detail.
//! - [`highlights_scene`] (`highlights`): glossy and mirror spheres on a dark floor under three
//!   point lights and a small bright emitter: highlights from under a pixel to a few pixels.
//!
//! `scenes/thin.gltf`, `scenes/stripes.gltf` and `scenes/highlights.gltf` are these written by
//! [`write_suite_gltf`] (`TRISAMPLE_WRITE_SCENES=1 cargo test --release --test suite
//! committed_suite_scenes` rewrites them).

use super::gltf::base64;
use super::{
    checker_scene, cornell_box, uv_sphere, write_gltf_with, BufferMode, Camera, Instance, Material, Mesh,
    PunctualLight, Scene, Texture, TextureRef,
};
use anyhow::{Context, Result};
use glam::{Mat4, Vec2, Vec3};
use serde_json::{json, Value};
use std::path::Path;

/// The built-in suite scenes by name, in the order `bench --suite` runs them.
pub const SUITE_SCENES: [&str; 5] = ["cornell", "checker", "thin", "stripes", "highlights"];

/// A built-in suite scene by name (see [`SUITE_SCENES`]).
pub fn suite_scene(name: &str) -> Option<Scene> {
    Some(match name {
        "cornell" => cornell_box(),
        "checker" => checker_scene(),
        "thin" => thin_scene(),
        "stripes" => stripes_scene(),
        "highlights" => highlights_scene(),
        _ => return None,
    })
}

/// The frame height the thin features' widths are given for.
pub const THIN_REFERENCE_HEIGHT: u32 = 512;

/// One thin feature of [`thin_scene`]: a box of square cross-section `width` (metres) around
/// the segment `a`–`b`, in a plane parallel to the image plane, so its projected width is the
/// same all along: `width_px` pixels at a 512-pixel-high frame (scale by height / 512).
#[derive(Clone, Debug, PartialEq)]
pub struct ThinFeature {
    /// Mesh name in the scene: `wire_h<k>`, `wire_v<k>`, `wire_d<k>`, `slat<k>`, `rail<k>`.
    pub name: String,
    pub a: Vec3,
    pub b: Vec3,
    pub width: f32,
    pub width_px: f32,
}

/// Where the thin features stand: wires 0.95 m in front of the camera, the fence 1.15 m.
const WIRE_Z: f32 = 0.15;
const FENCE_Z: f32 = 0.35;

/// Metres per pixel of a 512-pixel-high frame at world depth `z` of the Cornell camera.
fn pixel_at(z: f32) -> f32 {
    let c = cornell_box().camera;
    let tan_half = (c.fov_y_deg.to_radians() * 0.5).tan();
    (z - c.eye.z) * 2.0 * tan_half / THIN_REFERENCE_HEIGHT as f32
}

/// The thin features of [`thin_scene`], with their projected widths at 512² (Cornell camera:
/// 1.325 mm per pixel at the wires, 0.95 m from the eye; 1.604 mm at the fence, 1.15 m). The
/// camera looks along +Z, so world +X is screen left.
///
/// - `wire_h0..4`: horizontal wires across the box, 0.25, 0.5, 1, 2, 4 px, from y = 0.44 m down
///   (upper middle of the frame);
/// - `wire_v0..3`: hanging wires (15° off vertical), 0.25, 0.5, 1, 2 px (right of the frame);
/// - `wire_d0..2`: diagonal wires (30° above horizontal), 0.5, 1, 2 px (lower middle);
/// - `slat0..19`: the fence, 14 cm tall, five groups of four slats 0.25, 0.5, 1, 2, 3 px wide,
///   gaps twice the slat width, 8 px between groups (lower left);
/// - `rail0..1`: the fence's rails, 1 and 0.5 px, in front of the slats and 3 cm past them.
pub fn thin_features() -> Vec<ThinFeature> {
    let mut out = Vec::new();
    let pf = pixel_at(FENCE_Z);
    // `a` and `b` share their depth; the width in metres follows from it.
    let mut push = |name: String, a: Vec3, b: Vec3, px: f32| {
        out.push(ThinFeature { name, a, b, width: px * pixel_at(a.z), width_px: px });
    };
    for (k, px) in [0.25f32, 0.5, 1.0, 2.0, 4.0].into_iter().enumerate() {
        let y = 0.44 - 0.03 * k as f32;
        push(format!("wire_h{k}"), Vec3::new(0.02, y, WIRE_Z), Vec3::new(0.535, y, WIRE_Z), px);
    }
    let lean = 15f32.to_radians();
    for (k, px) in [0.25f32, 0.5, 1.0, 2.0].into_iter().enumerate() {
        let top = Vec3::new(0.05 + 0.035 * k as f32, 0.31, WIRE_Z);
        let len = 0.24;
        let bottom = top + Vec3::new(lean.sin(), -lean.cos(), 0.0) * len;
        push(format!("wire_v{k}"), top, bottom, px);
    }
    let rise = 30f32.to_radians();
    for (k, px) in [0.5f32, 1.0, 2.0].into_iter().enumerate() {
        let start = Vec3::new(0.2, 0.05 + 0.035 * k as f32, WIRE_Z);
        let end = start + Vec3::new(rise.cos(), rise.sin(), 0.0) * 0.2;
        push(format!("wire_d{k}"), start, end, px);
    }
    let mut x = 0.33f32;
    let mut slat = 0;
    for px in [0.25f32, 0.5, 1.0, 2.0, 3.0] {
        for i in 0..4 {
            let centre = x + 0.5 * px * pf;
            push(format!("slat{slat}"), Vec3::new(centre, 0.0, FENCE_Z), Vec3::new(centre, 0.14, FENCE_Z), px);
            slat += 1;
            x += px * pf * if i < 3 { 3.0 } else { 1.0 };
        }
        x += 8.0 * pf;
    }
    // The rails overhang the fence by 3 cm at each end.
    let (x0, x1) = (0.30, x + 0.03);
    for (k, (y, px)) in [(0.11f32, 1.0f32), (0.04, 0.5)].into_iter().enumerate() {
        push(format!("rail{k}"), Vec3::new(x0, y, FENCE_Z - pf), Vec3::new(x1, y, FENCE_Z - pf), px);
    }
    out
}

/// A flat-shaded box (12 triangles, outward-facing) of square cross-section `width` around the
/// segment `a`–`b`, one pair of faces parallel to the image plane (the xy plane).
fn beam(name: &str, a: Vec3, b: Vec3, width: f32, material: u32) -> Mesh {
    let axis = (b - a).normalize();
    let side = axis.cross(Vec3::Z).normalize_or(Vec3::X);
    let depth = axis.cross(side);
    let half = [0.5 * (b - a).length(), 0.5 * width, 0.5 * width];
    cuboid(name, 0.5 * (a + b), [axis, side, depth], half, material)
}

/// A flat-shaded box with orthonormal right-handed `axes` and half extents `half`.
fn cuboid(name: &str, centre: Vec3, axes: [Vec3; 3], half: [f32; 3], material: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for k in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = axes[k] * sign;
            let (ku, kv) = ((k + 1) % 3, (k + 2) % 3);
            let u = axes[ku];
            // n × u is ±axes[kv]: corners counter-clockwise seen from outside.
            let v = n.cross(u);
            let base = positions.len() as u32;
            for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push(centre + n * half[k] + u * (su * half[ku]) + v * (sv * half[kv]));
            }
            indices.push([base, base + 1, base + 2]);
            indices.push([base, base + 2, base + 3]);
        }
    }
    Mesh { name: name.to_string(), positions, indices, material, ..Default::default() }
}

/// The Cornell box (camera, walls, light) without its two blocks, with the [`thin_features`]:
/// dark wires (albedo 0.03) and a dark brown fence (0.12, 0.08, 0.05) against the lit walls.
pub fn thin_scene() -> Scene {
    let mut scene = cornell_box();
    scene.name = "thin".to_string();
    scene.meshes.retain(|m| !m.name.ends_with("_block"));
    let wire = scene.materials.len() as u32;
    scene.materials.push(Material::diffuse("wire", Vec3::splat(0.03)));
    scene.materials.push(Material::diffuse("fence", Vec3::new(0.12, 0.08, 0.05)));
    for f in thin_features() {
        let material = if f.name.starts_with("wire") { wire } else { wire + 1 };
        scene.meshes.push(beam(&f.name, f.a, f.b, f.width, material));
    }
    scene.instances = (0..scene.meshes.len() as u32).map(|mesh| Instance { mesh, transform: Mat4::IDENTITY }).collect();
    scene
}

/// Width of one stripe of [`stripes_scene`] on its plane (metres); a dark and a light stripe make
/// one texture period.
pub const STRIPE_WIDTH: f32 = 0.005;
/// The stripe plane's tilt above the horizontal (it leans back 55° from facing the camera).
const STRIPE_TILT_DEG: f32 = 35.0;

/// The 16×16 stripe texture: texel columns 0–7 dark (sRGB 40), 8–15 light (sRGB 220), so
/// stripes run along v.
pub fn stripe_texture() -> Texture {
    let mut rgba8 = Vec::with_capacity(16 * 16 * 4);
    for _y in 0..16 {
        for x in 0..16 {
            let v = if x < 8 { 40 } else { 220 };
            rgba8.extend([v, v, v, 255]);
        }
    }
    Texture { name: "stripes".to_string(), width: 16, height: 16, rgba8 }
}

/// A plane through (0, −0.9, −1.6) rising away from the camera at 35°, 4.6 m wide and 5 m deep
/// along its slope, under an overhead emitter and a sky; the camera at the origin looks down −Z
/// (40° field of view). Its left half carries vertical stripes, its right half horizontal ones
/// (the same texture with u and v swapped), [`STRIPE_WIDTH`] wide: at 512² about 1.9 px at the
/// bottom edge (1.8 m away), 1.45 px (vertical) / 1.0 px (horizontal) at mid-height (2.4 m) and
/// 0.6 / 0.2 px at the top (5.7 m); a thin strip of sky above the plane's far edge.
pub fn stripes_scene() -> Scene {
    let tilt = STRIPE_TILT_DEG.to_radians();
    let slope = Vec3::new(0.0, tilt.sin(), -tilt.cos());
    let origin = Vec3::new(0.0, -0.9, -1.6);
    let (half_width, length) = (2.3f32, 5.0f32);
    let period = 2.0 * STRIPE_WIDTH;
    // X × slope = (0, cos, sin): up and towards the camera.
    let normal = Vec3::X.cross(slope).normalize();
    let half = |name: &str, x0: f32, x1: f32, swap: bool| {
        let corners = [(x0, 0.0), (x1, 0.0), (x1, length), (x0, length)];
        let positions: Vec<Vec3> = corners.iter().map(|&(x, t)| origin + Vec3::X * x + slope * t).collect();
        let uvs = corners
            .iter()
            .map(|&(x, t)| if swap { Vec2::new(t / period, x / period) } else { Vec2::new(x / period, t / period) })
            .collect();
        // Counter-clockwise seen from the normal's side.
        let indices = if (positions[1] - positions[0]).cross(positions[2] - positions[0]).dot(normal) > 0.0 {
            vec![[0, 1, 2], [0, 2, 3]]
        } else {
            vec![[0, 2, 1], [0, 3, 2]]
        };
        Mesh {
            name: name.to_string(),
            normals: vec![normal; 4],
            positions,
            indices,
            material: 0,
            uvs,
            ..Default::default()
        }
    };
    let sun = |name: &str| {
        let (c, h, y) = (Vec3::new(0.0, 2.5, -2.0), 1.0f32, 2.5f32);
        Mesh {
            uvs: Vec::new(),
            name: name.to_string(),
            positions: vec![
                Vec3::new(c.x + h, y, c.z - h),
                Vec3::new(c.x + h, y, c.z + h),
                Vec3::new(c.x - h, y, c.z + h),
                Vec3::new(c.x - h, y, c.z - h),
            ],
            normals: vec![Vec3::NEG_Y; 4],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            material: 1,
            ..Default::default()
        }
    };
    let meshes = vec![
        half("stripes_vertical", -half_width, 0.0, false),
        half("stripes_horizontal", 0.0, half_width, true),
        sun("light"),
    ];
    let plane = Material { base_color_texture: Some(TextureRef::new(0)), ..Material::diffuse("striped", Vec3::ONE) };
    let light = Material { emittance: Vec3::splat(12.0), ..Material::diffuse("light", Vec3::splat(0.8)) };
    Scene {
        name: "stripes".to_string(),
        instances: (0..meshes.len() as u32).map(|mesh| Instance { mesh, transform: Mat4::IDENTITY }).collect(),
        meshes,
        materials: vec![plane, light],
        camera: Camera { eye: Vec3::ZERO, target: Vec3::NEG_Z, up: Vec3::Y, fov_y_deg: 40.0 },
        background: Vec3::new(0.35, 0.5, 0.8),
        punctual_lights: Vec::new(),
        textures: vec![stripe_texture()],
        sky: None,
    }
}

/// Three rows of five spheres (radius 8–16 cm) on a dark floor: glossy gold (roughness 0.1),
/// glossy plastic (0.25, half specular) and mirror chrome, under three point lights (hard,
/// tiny GGX highlights) and a small bright 12 cm emitter (its reflection in the mirror spheres is
/// a spot of about a pixel at 512²); the background is near black.
pub fn highlights_scene() -> Scene {
    let gold = Material { reflectance: 1.0, roughness: 0.1, ..Material::diffuse("gold", Vec3::new(1.0, 0.78, 0.34)) };
    let plastic =
        Material { reflectance: 0.5, roughness: 0.25, ..Material::diffuse("plastic", Vec3::new(0.7, 0.12, 0.1)) };
    let chrome = Material { reflectance: 1.0, roughness: 0.0, ..Material::diffuse("chrome", Vec3::splat(0.9)) };
    let floor = Material::diffuse("floor", Vec3::splat(0.12));
    let lamp = Material { emittance: Vec3::splat(400.0), ..Material::diffuse("lamp", Vec3::splat(0.8)) };
    let materials = vec![floor, gold, plastic, chrome, lamp];
    let s = 3.0f32;
    let floor_mesh = Mesh {
        uvs: Vec::new(),
        name: "floor".to_string(),
        positions: vec![Vec3::new(-s, 0.0, -s), Vec3::new(-s, 0.0, s), Vec3::new(s, 0.0, s), Vec3::new(s, 0.0, -s)],
        normals: vec![Vec3::Y; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
        ..Default::default()
    };
    let (lc, lh) = (Vec3::new(0.4, 2.2, 0.2), 0.06f32);
    let lamp_mesh = Mesh {
        uvs: Vec::new(),
        name: "lamp".to_string(),
        positions: vec![
            Vec3::new(lc.x + lh, lc.y, lc.z - lh),
            Vec3::new(lc.x + lh, lc.y, lc.z + lh),
            Vec3::new(lc.x - lh, lc.y, lc.z + lh),
            Vec3::new(lc.x - lh, lc.y, lc.z - lh),
        ],
        normals: vec![Vec3::NEG_Y; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 4,
        ..Default::default()
    };
    let meshes = vec![
        floor_mesh,
        uv_sphere("gold_sphere", 16, 32, 1),
        uv_sphere("plastic_sphere", 16, 32, 2),
        uv_sphere("chrome_sphere", 16, 32, 3),
        lamp_mesh,
    ];
    let mut instances = vec![Instance { mesh: 0, transform: Mat4::IDENTITY }];
    for (row, z) in [0.6f32, -0.3, -1.2].into_iter().enumerate() {
        for col in 0..5 {
            let r = 0.08 + 0.02 * ((col + row) % 5) as f32;
            let x = -1.2 + 0.6 * col as f32 + 0.1 * row as f32;
            let t = Mat4::from_scale_rotation_translation(Vec3::splat(r), glam::Quat::IDENTITY, Vec3::new(x, r, z));
            instances.push(Instance { mesh: 1 + row as u32, transform: t });
        }
    }
    instances.push(Instance { mesh: 4, transform: Mat4::IDENTITY });
    Scene {
        name: "highlights".to_string(),
        meshes,
        instances,
        materials,
        camera: Camera {
            eye: Vec3::new(0.0, 1.1, 3.0),
            target: Vec3::new(0.0, 0.1, -0.4),
            up: Vec3::Y,
            fov_y_deg: 38.0,
        },
        background: Vec3::splat(0.01),
        punctual_lights: vec![
            PunctualLight::point(Vec3::new(-1.6, 2.0, 1.4), Vec3::new(1.0, 0.95, 0.85), 6.0),
            PunctualLight::point(Vec3::new(1.5, 2.6, -0.4), Vec3::new(0.85, 0.9, 1.0), 8.0),
            PunctualLight::point(Vec3::new(0.2, 1.2, 2.6), Vec3::ONE, 2.0),
        ],
        textures: Vec::new(),
        sky: None,
    }
}

/// Writes a scene as `.gltf` with everything embedded, including what `write_gltf` does not
/// write yet: TEXCOORD_0 and base-colour textures (PNG images in a second embedded buffer).
pub fn write_suite_gltf(scene: &Scene, path: &Path) -> Result<()> {
    write_gltf_with(scene, path, BufferMode::Embedded)?;
    if scene.textures.is_empty() && scene.meshes.iter().all(|m| m.uvs.is_empty()) {
        return Ok(());
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("reading back {}", path.display()))?;
    let mut doc: Value = serde_json::from_str(&text)?;
    add_textures(&mut doc, scene)?;
    let mut text = serde_json::to_string_pretty(&doc)?;
    text.push('\n');
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Adds TEXCOORD_0 accessors, images, textures and `baseColorTexture` references to a document
/// `write_gltf` made of `scene` (meshes and materials in the scene's order).
fn add_textures(doc: &mut Value, scene: &Scene) -> Result<()> {
    let buffer = doc["buffers"].as_array().map_or(0, Vec::len);
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut view = |bin: &mut Vec<u8>, bytes: &[u8]| {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        views.push(json!({ "buffer": buffer, "byteOffset": bin.len(), "byteLength": bytes.len() }));
        bin.extend_from_slice(bytes);
        views.len() - 1
    };
    let first_view = doc["bufferViews"].as_array().map_or(0, Vec::len);
    let first_accessor = doc["accessors"].as_array().map_or(0, Vec::len);
    let mut accessors = Vec::new();
    for (i, mesh) in scene.meshes.iter().enumerate().filter(|(_, m)| !m.uvs.is_empty()) {
        let v = view(&mut bin, bytemuck::cast_slice(&mesh.uvs));
        accessors.push(
            json!({ "bufferView": first_view + v, "componentType": 5126, "count": mesh.uvs.len(), "type": "VEC2" }),
        );
        doc["meshes"][i]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(first_accessor + accessors.len() - 1);
    }
    let mut images = Vec::new();
    for t in &scene.textures {
        let img = image::RgbaImage::from_raw(t.width, t.height, t.rgba8.clone())
            .with_context(|| format!("texture '{}': {}x{} does not match its bytes", t.name, t.width, t.height))?;
        let mut png = std::io::Cursor::new(Vec::new());
        img.write_to(&mut png, image::ImageFormat::Png).with_context(|| format!("encoding texture '{}'", t.name))?;
        let v = view(&mut bin, png.get_ref());
        images.push(json!({ "bufferView": first_view + v, "mimeType": "image/png", "name": t.name }));
    }
    for (i, m) in scene.materials.iter().enumerate() {
        if let Some(t) = m.base_color_texture {
            doc["materials"][i]["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": t.texture });
        }
    }
    let push_all = |doc: &mut Value, key: &str, items: Vec<Value>| {
        if !doc[key].is_array() {
            doc[key] = json!([]);
        }
        doc[key].as_array_mut().expect("array").extend(items);
    };
    push_all(doc, "bufferViews", views);
    push_all(doc, "accessors", accessors);
    if !images.is_empty() {
        doc["textures"] = Value::Array((0..images.len()).map(|i| json!({ "source": i })).collect());
        doc["images"] = Value::Array(images);
    }
    let uri = format!("data:application/octet-stream;base64,{}", base64::encode(&bin));
    push_all(doc, "buffers", vec![json!({ "byteLength": bin.len(), "uri": uri })]);
    Ok(())
}

/// Writes the three generated suite scenes into `dir` as `<name>.gltf`.
pub fn write_suite_scenes(dir: &Path) -> Result<()> {
    for (name, scene) in [("thin", thin_scene()), ("stripes", stripes_scene()), ("highlights", highlights_scene())] {
        write_suite_gltf(&scene, &dir.join(format!("{name}.gltf")))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_suite_scene_validates() {
        for name in SUITE_SCENES {
            let s = suite_scene(name).unwrap();
            s.validate().unwrap_or_else(|e| panic!("{name}: {e:#}"));
        }
        assert!(suite_scene("nope").is_none());
    }

    #[test]
    fn thin_feature_widths_are_what_they_say() {
        let features = thin_features();
        assert_eq!(features.len(), 5 + 4 + 3 + 20 + 2);
        let c = cornell_box().camera;
        let tan_half = (c.fov_y_deg.to_radians() * 0.5).tan();
        for f in &features {
            // Projected width at 512 px: width / (depth · 2 tan(fov/2) / 512).
            let px = f.width / ((f.a.z - c.eye.z) * 2.0 * tan_half / 512.0);
            assert!((px - f.width_px).abs() < 1e-3 * f.width_px.max(1.0), "{}: {px} vs {}", f.name, f.width_px);
            assert!(f.a.z == f.b.z, "{}: not parallel to the image plane", f.name);
        }
        let widths: Vec<f32> = features.iter().map(|f| f.width_px).collect();
        assert_eq!(widths.iter().copied().fold(f32::INFINITY, f32::min), 0.25);
        assert_eq!(widths.iter().copied().fold(0.0, f32::max), 4.0);
        // Every feature inside the box (x in [0, 0.55], y in [0, 0.55], in front of the back wall).
        for f in &features {
            for p in [f.a, f.b] {
                assert!((0.0..0.55).contains(&p.x) && (0.0..0.55).contains(&p.y) && p.z < 0.55, "{}: {p}", f.name);
            }
        }
    }

    #[test]
    fn beams_are_closed_and_outward_facing() {
        let m = beam("b", Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 1.0, 1.0), 0.1, 0);
        let centre = Vec3::new(0.5, 0.5, 1.0);
        assert_eq!(m.indices.len(), 12);
        for t in &m.indices {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let n = (b - a).cross(c - a);
            assert!(n.dot((a + b + c) / 3.0 - centre) > 0.0, "inward face {t:?}");
        }
        // The width across the axis is 0.1 in the image plane and in depth.
        let zs: Vec<f32> = m.positions.iter().map(|p| p.z).collect();
        let span = zs.iter().copied().fold(f32::MIN, f32::max) - zs.iter().copied().fold(f32::MAX, f32::min);
        assert!((span - 0.1).abs() < 1e-6);
    }

    #[test]
    fn stripe_plane_faces_the_camera() {
        let s = stripes_scene();
        for m in &s.meshes[..2] {
            let [a, b, c] = m.indices[0].map(|i| m.positions[i as usize]);
            let n = (b - a).cross(c - a);
            assert!(n.dot(s.camera.eye - a) > 0.0 && n.dot(m.normals[0]) > 0.0, "{}", m.name);
            assert_eq!(m.uvs.len(), 4);
        }
    }
}
