//! glTF features that real assets use, each in a file the test writes itself (tests/gltf_builder):
//! textures (JPEG, metallic-roughness, emissive, normal maps, texture transforms, TEXCOORD_1,
//! sampler modes), geometry (quantized, meshopt-compressed, sparse, instanced, strips, vertex
//! colours, primitives that are not triangles), alpha masks on both back-ends for primary and
//! shadow rays, and what a file without lights or camera gets (the default rig, the framing
//! camera, the automatic exposure). Every GPU test renders on both back-ends with the validation
//! layer on, checks predicted values and that the back-ends agree, and saves its images under
//! the target's tmp folder (gltf_features_*.png).

mod common;
mod gltf_builder;

use common::*;
use glam::{Vec2, Vec3};
use gltf_builder::*;
use serde_json::json;
use trisample::render::{Frame, RenderSettings};
use trisample::scene::*;

const PI: f32 = std::f32::consts::PI;

/// Renders `scene` on both back-ends (validation on), saves the images, checks that they agree
/// (at least `share` of the pixels within 2 steps), and returns the frames (ray query first).
fn render_both(scene: &Scene, settings: &RenderSettings, name: &str, share: f64) -> Vec<Frame> {
    let frames: Vec<Frame> = BACKENDS
        .iter()
        .map(|&b| {
            let mut r = renderer(b, scene.clone());
            let f = r.render(settings).expect("render");
            assert_no_validation_messages(&r);
            assert_finite_frame(&f, name);
            save_for_inspection(&f.image, &format!("gltf_features_{name}_{b:?}"));
            f
        })
        .collect();
    let (close, mean) = display_agreement(&frames[0].image, &frames[1].image, 2);
    assert!(close >= share, "{name}: back-ends agree on {close:.4} of the pixels (mean {mean:.3} steps), want {share}");
    frames
}

fn settings(w: u32, h: u32) -> RenderSettings {
    RenderSettings { width: w, height: h, light_samples: 4, ..RenderSettings::default() }
}

fn lum(p: [u8; 4]) -> f64 {
    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
}

/// A Y-up floor (8×8, grey) with a unit cube on it, no lights, no camera.
fn floor_and_cube(doc: &mut Doc) {
    let floor_mat = doc.material(json!({ "name": "floor", "pbrMetallicRoughness": { "baseColorFactor": [0.6, 0.6, 0.6, 1.0], "metallicFactor": 0.0 } }));
    let cube_mat = doc.material(json!({ "name": "cube", "pbrMetallicRoughness": { "baseColorFactor": [0.8, 0.3, 0.2, 1.0], "metallicFactor": 0.0 } }));
    let mut floor = quad_primitive(doc, 4.0, 0.0);
    floor["material"] = json!(floor_mat);
    let m = doc.mesh(json!([floor]));
    doc.node(json!({ "mesh": m }));
    let mut faces = Vec::new();
    for (axis, sign) in [(0, 1.0f32), (0, -1.0), (1, 1.0), (1, -1.0), (2, 1.0), (2, -1.0)] {
        let n = Vec3::from_array(std::array::from_fn(|k| if k == axis { sign } else { 0.0 }));
        let u = Vec3::from_array(std::array::from_fn(|k| if k == (axis + 1) % 3 { 1.0 } else { 0.0 }));
        let v = n.cross(u);
        faces.push((n, u, v));
    }
    let (mut p, mut nn, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for (n, u, v) in faces {
        let b = p.len() as u32;
        for (a, c) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            p.push((n + u * a + v * c) * 0.5 + Vec3::new(0.0, 0.5, 0.0));
            nn.push(n);
        }
        idx.extend([b, b + 1, b + 2, b, b + 2, b + 3]);
    }
    let (pa, na, ia) = (doc.vec3s(&p), doc.vec3s(&nn), doc.indices(&idx));
    let cube =
        doc.mesh(json!([{ "attributes": { "POSITION": pa, "NORMAL": na }, "indices": ia, "material": cube_mat }]));
    doc.node(json!({ "mesh": cube }));
}

#[test]
fn a_light_less_file_gets_the_default_rig_and_a_framing_camera() {
    let dir = tmp_dir("rig");
    let mut doc = Doc::new();
    floor_and_cube(&mut doc);
    let path = doc.write(&dir, "lightless");
    let mut loaded = load_scene_with(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(!has_own_lights(&loaded.scene));
    let lighting = apply_lighting(&mut loaded.scene, LightsChoice::Auto, BackgroundChoice::Auto);
    assert_eq!(lighting.lights, "default rig");
    assert!(lighting.warnings.iter().any(|w| w.contains("no lights of its own")), "{lighting:?}");
    let scene = loaded.scene;
    assert_eq!(auto_exposure(&scene).exposure, 1.0, "the rig is metered at exposure 1");
    let (w, h) = (64, 48);
    let s = settings(w, h);
    let frames = render_both(&scene, &s, "rig", 0.97);
    // The framing camera (scene/gltf/camera.rs), in closed form: it looks down from azimuth 30°
    // and elevation 20°; the floor (8×8) makes this a ground-plane scene, so the central 0.6 of
    // its width is fitted and the view raised until that part's nearest corner sits on the
    // bottom margin (5 %): the lowest of those corners is at ndc y = −0.95 and all are in view.
    let c = &scene.camera;
    let (az, el) = (30f32.to_radians(), 20f32.to_radians());
    let along = Vec3::new(-az.sin() * el.cos(), -el.sin(), -az.cos() * el.cos());
    assert!(((c.target - c.eye).normalize() - along).length() < 1e-5, "framing from {} to {}", c.eye, c.target);
    let ndc = |p: Vec3| {
        let (x, y) = screen_position(&scene, w, h, p);
        (2.0 * x / w as f32 - 1.0, 1.0 - 2.0 * y / h as f32)
    };
    let fitted: Vec<(f32, f32)> = (0..8)
        .map(|i| {
            Vec3::new(if i & 1 == 0 { -2.4 } else { 2.4 }, (i >> 1 & 1) as f32, if i & 4 == 0 { -2.4 } else { 2.4 })
        })
        .map(ndc)
        .collect();
    let lowest = fitted.iter().map(|p| p.1).fold(f32::MAX, f32::min);
    assert!((lowest + 0.95).abs() < 1e-4, "the fitted floor's nearest corner at ndc y {lowest}");
    assert!(fitted.iter().all(|&(x, y)| x.abs() <= 1.0 && y.abs() <= 1.0), "{fitted:?}");
    // So the cube, the scene's only object above the floor, is wholly in view and not a speck.
    let corners: Vec<(f32, f32)> = (0..8)
        .map(|i| {
            Vec3::new(if i & 1 == 0 { -0.5 } else { 0.5 }, (i >> 1 & 1) as f32, if i & 4 == 0 { -0.5 } else { 0.5 })
        })
        .map(ndc)
        .collect();
    assert!(corners.iter().all(|&(x, y)| x.abs() < 1.0 && y.abs() < 1.0), "{corners:?}");
    let tall =
        corners.iter().map(|p| p.1).fold(f32::MIN, f32::max) - corners.iter().map(|p| p.1).fold(f32::MAX, f32::min);
    assert!(tall > 0.3, "the cube spans {tall} of the frame's 2 in ndc");
    // The cube's top faces up, unoccluded: the rig's closed form for its albedo, on both back-ends.
    let (x, y) = common::project(&scene, w, h, Vec3::new(0.0, 1.0, 0.0));
    let want = common::rig_radiance_facing_up(Vec3::new(0.8, 0.3, 0.2), s.light_samples);
    for f in &frames {
        common::assert_radiance(f, x, y, want, "the cube's top under the rig");
    }
}

fn load(path: &std::path::Path) -> Loaded {
    load_scene_with(path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"))
}

fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear(c: [u8; 3]) -> Vec3 {
    Vec3::new(srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]))
}

/// The camera straight above the origin at height 2 (image up = −Z... +Z as in tests/shading.rs),
/// `fov`°, and a directional light straight down of irradiance π: a white Lambertian floor has
/// radiance 1.
fn top_down(scene: &mut Scene, fov: f32) {
    scene.camera = Camera { eye: Vec3::new(0.0, 2.0, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: fov };
    scene.punctual_lights = vec![PunctualLight::directional(Vec3::NEG_Y, Vec3::ONE, PI)];
}

/// Linear radiance at the pixel that world point `p` projects to.
fn radiance_at(scene: &Scene, f: &Frame, p: Vec3) -> Vec3 {
    let (w, h) = (f.image.width, f.image.height);
    let (x, y) = project(scene, w, h, p);
    Vec3::from_slice(&f.hdr[(y * w + x) as usize][..3])
}

fn assert_close(got: Vec3, want: Vec3, rel: f32, what: &str) {
    let tol = rel * want.max_element().max(0.02);
    assert!((got - want).abs().max_element() <= tol, "{what}: radiance {got}, predicted {want} (±{tol})");
}

/// An RGBA image of `n`×`n` texels in four quadrants: (u < ½, v < ½), (u ≥ ½, v < ½), (u < ½,
/// v ≥ ½), (u ≥ ½, v ≥ ½) coloured q[0..4] (image rows top to bottom = v from 0).
fn quadrants(n: u32, q: [[u8; 4]; 4]) -> image::RgbaImage {
    image::RgbaImage::from_fn(n, n, |x, y| image::Rgba(q[(2 * (y >= n / 2) as usize) + (x >= n / 2) as usize]))
}

/// A floor quad (half 1 at y = 0, uv 0..1) with material `mat` (JSON), in a new document.
fn floor_doc(mat: serde_json::Value) -> (Doc, usize) {
    let mut doc = Doc::new();
    let m = doc.material(mat);
    let mut prim = quad_primitive(&mut doc, 1.0, 0.0);
    prim["material"] = json!(m);
    let mesh = doc.mesh(json!([prim]));
    let node = doc.node(json!({ "mesh": mesh }));
    (doc, node)
}

/// World point of floor uv (u, v) (u along +x, v along +z over [−1, 1]).
fn at_uv(u: f32, v: f32) -> Vec3 {
    Vec3::new(2.0 * u - 1.0, 0.0, 2.0 * v - 1.0)
}

#[test]
fn a_jpeg_textured_quad_shows_its_decoded_texels() {
    let dir = tmp_dir("jpeg");
    let colours = [[200u8, 60, 40, 255], [40, 180, 70, 255], [50, 70, 210, 255], [230, 220, 90, 255]];
    let img = quadrants(32, colours);
    let (mut doc, _) =
        floor_doc(json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 }, "metallicFactor": 0.0 } }));
    let im = doc.image(&img, true);
    doc.texture(im, serde_json::Value::Null);
    let path = doc.write(&dir, "jpeg");
    let loaded = load(&path);
    assert!(loaded.ignored.is_empty(), "{:?}", loaded.ignored);
    let mut scene = loaded.scene;
    assert_eq!(scene.textures.len(), 1);
    // What the JPEG decodes to (lossy): the texel at each quadrant's centre, as image decodes it.
    let decoded = scene.textures[0].clone();
    let texel = |x: u32, y: u32| {
        let at = ((y * 32 + x) * 4) as usize;
        [decoded.rgba8[at], decoded.rgba8[at + 1], decoded.rgba8[at + 2]]
    };
    top_down(&mut scene, 40.0);
    let frames = render_both(&scene, &settings(32, 32), "jpeg", 0.98);
    for (k, (u, v)) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)].into_iter().enumerate() {
        let t = texel((u * 32.0) as u32, (v * 32.0) as u32);
        for c in 0..3 {
            assert!(t[c].abs_diff(colours[k][c]) <= 6, "JPEG quadrant {k} decodes to {t:?}, was {:?}", colours[k]);
        }
        for f in &frames {
            assert_close(radiance_at(&scene, f, at_uv(u, v)), linear(t), 0.02, &format!("JPEG quadrant {k}"));
        }
    }
}

#[test]
fn a_metallic_roughness_texture_makes_metal_and_roughness_vary_across_the_surface() {
    let dir = tmp_dir("metal_rough");
    // Quadrants (G = roughness, B = metallic, linear): rough dielectric, smooth metal, half metal
    // (B = 128: 0.502 linear, 0.216 were it decoded as sRGB), rough metal.
    let q = [[0, 255, 0, 255], [0, 0, 255, 255], [0, 0, 128, 255], [0, 255, 255, 255]];
    let (mut doc, _) = floor_doc(json!({ "pbrMetallicRoughness": {
        "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 1.0, "roughnessFactor": 1.0,
        "metallicRoughnessTexture": { "index": 0 } } }));
    let im = doc.image(&quadrants(16, q), false);
    doc.texture(im, json!({ "magFilter": 9728, "minFilter": 9728 }));
    let path = doc.write(&dir, "mr");
    let mut scene = load(&path).scene;
    assert!(scene.materials[0].metallic_roughness_texture.is_some());
    top_down(&mut scene, 40.0);
    let bg = Vec3::new(0.25, 0.5, 0.75);
    scene.background = bg;
    assert!(ShadingFeatures::of(&scene).material_maps);
    let frames = render_both(&scene, &settings(32, 32), "metal_rough", 0.98);
    let m = 128.0 / 255.0;
    // GGX with α = 1 (D = 1/π) lit head-on (cos_i = 1, Smith-Schlick G with k = ½), seen from
    // the camera: f = D · G(cos_o) / (4 cos_o), radiance π · f.
    let ggx = |p: Vec3| {
        let cos_o = (scene.camera.eye - p).normalize().y;
        let g = cos_o / (cos_o * 0.5 + 0.5);
        PI * (1.0 / PI) * g / (4.0 * cos_o)
    };
    let want = [
        Vec3::ONE,                           // Lambertian: ρ/π · π
        bg,                                  // a mirror sees the background straight up
        Vec3::ONE * (1.0 - m) + bg * m,      // half diffuse, half mirror
        Vec3::splat(ggx(at_uv(0.75, 0.75))), // rough metal: the GGX highlight only
    ];
    for (k, (u, v)) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)].into_iter().enumerate() {
        for f in &frames {
            assert_close(
                radiance_at(&scene, f, at_uv(u, v)),
                want[k],
                0.02,
                &format!("metallic-roughness quadrant {k}"),
            );
        }
    }
}

#[test]
fn an_emissive_texture_emits_its_pattern_times_the_factor() {
    let dir = tmp_dir("emissive");
    let q = [[255, 255, 255, 255], [0, 0, 0, 255], [200, 100, 50, 255], [0, 0, 0, 255]];
    let (mut doc, _) = floor_doc(json!({
        "pbrMetallicRoughness": { "baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0 },
        "emissiveFactor": [1.0, 0.5, 0.25], "emissiveTexture": { "index": 0 },
        "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 2.0 } } }));
    doc.use_extension("KHR_materials_emissive_strength", false);
    let im = doc.image(&quadrants(16, q), false);
    doc.texture(im, json!({ "magFilter": 9728, "minFilter": 9728 }));
    let path = doc.write(&dir, "emissive");
    let mut scene = load(&path).scene;
    assert!(!has_own_lights(&scene), "a textured emitter is not a light source for the default rig's choice");
    top_down(&mut scene, 40.0);
    scene.punctual_lights.clear();
    let frames = render_both(&scene, &settings(32, 32), "emissive", 0.98);
    let factor = Vec3::new(1.0, 0.5, 0.25) * 2.0;
    let want = [factor, Vec3::ZERO, factor * linear([200, 100, 50]), Vec3::ZERO];
    for (k, (u, v)) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)].into_iter().enumerate() {
        for f in &frames {
            assert_close(radiance_at(&scene, f, at_uv(u, v)), want[k], 0.02, &format!("emissive quadrant {k}"));
        }
    }
}

/// A normal-map texel encoding the tangent-space normal `n` (RGB = n · ½ + ½).
fn encode_normal(n: Vec3) -> [u8; 4] {
    let e = |c: f32| ((c * 0.5 + 0.5) * 255.0).round() as u8;
    [e(n.x), e(n.y), e(n.z), 255]
}

fn decode_normal(t: [u8; 4]) -> Vec3 {
    Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32) / 255.0 * 2.0 - 1.0
}

#[test]
fn a_normal_map_tilts_the_shading_normal_the_predicted_way() {
    let dir = tmp_dir("normal_map");
    let tilt = 25f32.to_radians();
    // Quadrants: flat, tilted towards +u (tangent, +x), towards +v (bitangent, +z), towards −v.
    let tn = [
        Vec3::Z,
        Vec3::new(tilt.sin(), 0.0, tilt.cos()),
        Vec3::new(0.0, tilt.sin(), tilt.cos()),
        Vec3::new(0.0, -tilt.sin(), tilt.cos()),
    ];
    let q = tn.map(encode_normal);
    // Light from the +x, +z side, 40° from the zenith: tilts towards it brighten, away darken.
    let wi =
        Vec3::new(40f32.to_radians().sin() * 0.6, 40f32.to_radians().cos(), 40f32.to_radians().sin() * 0.8).normalize();
    let mut images = Vec::new();
    for with_tangents in [true, false] {
        let mut doc = Doc::new();
        let m =
            doc.material(json!({ "pbrMetallicRoughness": { "metallicFactor": 0.0 }, "normalTexture": { "index": 0 } }));
        let mut prim = quad_primitive(&mut doc, 1.0, 0.0);
        if with_tangents {
            // u grows along +x, v along +z: bitangent +z = cross(N, T) · w with N = +y, T = +x → w = −1.
            let t = doc.floats(&[1.0, 0.0, 0.0, -1.0].repeat(4), "VEC4");
            prim["attributes"]["TANGENT"] = json!(t);
        }
        prim["material"] = json!(m);
        let mesh = doc.mesh(json!([prim]));
        doc.node(json!({ "mesh": mesh }));
        let im = doc.image(&quadrants(16, q), false);
        doc.texture(im, json!({ "magFilter": 9728, "minFilter": 9728 }));
        let path = doc.write(&dir, if with_tangents { "tangents" } else { "mikktspace" });
        let mut scene = load(&path).scene;
        assert_eq!(scene.meshes[0].tangents.len(), 4, "tangents given or generated");
        for t in &scene.meshes[0].tangents {
            assert!(
                (*t - glam::Vec4::new(1.0, 0.0, 0.0, -1.0)).length() < 1e-4,
                "tangent {t} (MikkTSpace must match the file's)"
            );
        }
        top_down(&mut scene, 40.0);
        scene.punctual_lights = vec![PunctualLight::directional(-wi, Vec3::ONE, PI)];
        let name = if with_tangents { "normal_map_tangents" } else { "normal_map_mikktspace" };
        let frames = render_both(&scene, &settings(32, 32), name, 0.98);
        for (k, (u, v)) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)].into_iter().enumerate() {
            let t = decode_normal(q[k]);
            let n = (Vec3::X * t.x + Vec3::Z * t.y + Vec3::Y * t.z).normalize();
            let want = Vec3::splat(n.dot(wi).max(0.0));
            for f in &frames {
                assert_close(radiance_at(&scene, f, at_uv(u, v)), want, 0.02, &format!("{name}: quadrant {k}"));
            }
        }
        let flat = wi.y;
        let towards = radiance_at(&scene, &frames[0], at_uv(0.25, 0.75)).x;
        let away = radiance_at(&scene, &frames[0], at_uv(0.75, 0.75)).x;
        assert!(towards > flat * 1.05 && away < flat * 0.9, "{name}: +v tilt {towards}, −v tilt {away}, flat {flat}");
        images.push(frames.into_iter().next().unwrap().image);
    }
    let (close, _) = display_agreement(&images[0], &images[1], 1);
    assert!(close > 0.99, "MikkTSpace tangents render like the file's: {close}");
}

/// uv' of the KHR_texture_transform spec: T(offset) · R(rotation) · S(scale) · (u, v, 1), with
/// R = [[cos, sin], [−sin, cos]].
fn spec_transform(uv: Vec2, offset: Vec2, rotation: f32, scale: Vec2) -> Vec2 {
    let s = uv * scale;
    let (sin, cos) = rotation.sin_cos();
    Vec2::new(cos * s.x + sin * s.y, -sin * s.x + cos * s.y) + offset
}

/// Which quadrant of `quadrants` uv (wrapped by REPEAT) falls in.
fn quadrant_of(uv: Vec2) -> usize {
    let f = uv - uv.floor();
    2 * (f.y >= 0.5) as usize + (f.x >= 0.5) as usize
}

#[test]
fn a_texture_transform_offsets_rotates_and_scales_the_uvs() {
    let dir = tmp_dir("texture_transform");
    let colours = [[230u8, 40, 40, 255], [40, 230, 40, 255], [40, 40, 230, 255], [230, 230, 40, 255]];
    let cases = [
        ("offset", Vec2::new(0.5, 0.0), 0.0, Vec2::ONE),
        ("rotation", Vec2::ZERO, PI / 2.0, Vec2::ONE),
        ("all", Vec2::new(0.1, 0.3), 0.4, Vec2::new(1.5, 0.75)),
    ];
    for (name, offset, rotation, scale) in cases {
        let transform = json!({ "offset": offset.to_array(), "rotation": rotation, "scale": scale.to_array() });
        let (mut doc, _) = floor_doc(json!({ "pbrMetallicRoughness": { "metallicFactor": 0.0,
            "baseColorTexture": { "index": 0, "extensions": { "KHR_texture_transform": transform } } } }));
        doc.use_extension("KHR_texture_transform", true);
        let im = doc.image(&quadrants(16, colours), false);
        doc.texture(im, json!({ "magFilter": 9728, "minFilter": 9728 }));
        let path = doc.write(&dir, name);
        let loaded = load(&path);
        assert!(loaded.ignored.is_empty(), "{name}: {:?}", loaded.ignored);
        let mut scene = loaded.scene;
        // 62°: the whole floor (±1) is in view.
        top_down(&mut scene, 62.0);
        let frames = render_both(&scene, &settings(64, 64), &format!("texture_transform_{name}"), 0.97);
        // Points well inside the transformed quadrants (away from their edges).
        let mut checked = 0;
        for i in 0..8 {
            for j in 0..8 {
                let uv = Vec2::new((i as f32 + 0.5) / 8.0, (j as f32 + 0.5) / 8.0);
                let t = spec_transform(uv, offset, rotation, scale);
                let f = t - t.floor();
                let margin = 0.08;
                if [f.x, f.y].iter().any(|&c| (c - 0.5).abs() < margin || c < margin || c > 1.0 - margin) {
                    continue;
                }
                let c = colours[quadrant_of(t)];
                let want = linear([c[0], c[1], c[2]]);
                for fr in &frames {
                    assert_close(radiance_at(&scene, fr, at_uv(uv.x, uv.y)), want, 0.03, &format!("{name} at uv {uv}"));
                }
                checked += 1;
            }
        }
        assert!(checked >= 10, "{name}: only {checked} points checked");
    }
}

#[test]
fn texcoord_1_and_sampler_wrap_modes_are_honoured() {
    let dir = tmp_dir("texcoord1_wrap");
    let colours = [[230u8, 40, 40, 255], [40, 230, 40, 255], [40, 40, 230, 255], [230, 230, 40, 255]];
    // TEXCOORD_1 spans −0.5..1.5 over the floor; the texture on it is sampled CLAMP_TO_EDGE (s)
    // and MIRRORED_REPEAT (t).
    let mut doc = Doc::new();
    let m = doc.material(
        json!({ "pbrMetallicRoughness": { "metallicFactor": 0.0, "baseColorTexture": { "index": 0, "texCoord": 1 } } }),
    );
    let mut prim = quad_primitive(&mut doc, 1.0, 0.0);
    let (_, _, uv, _) = quad(1.0, 0.0);
    let uv1: Vec<Vec2> = uv.iter().map(|t| *t * 2.0 - 0.5).collect();
    let a = doc.vec2s(&uv1);
    prim["attributes"]["TEXCOORD_1"] = json!(a);
    prim["material"] = json!(m);
    let mesh = doc.mesh(json!([prim]));
    doc.node(json!({ "mesh": mesh }));
    let im = doc.image(&quadrants(16, colours), false);
    doc.texture(im, json!({ "magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33648 }));
    let path = doc.write(&dir, "uv1");
    let mut scene = load(&path).scene;
    let t = scene.materials[0].base_color_texture.unwrap();
    assert_eq!((t.tex_coord, t.sampler.wrap_s, t.sampler.wrap_t), (1, Wrap::ClampToEdge, Wrap::MirroredRepeat));
    top_down(&mut scene, 40.0);
    let frames = render_both(&scene, &settings(48, 48), "texcoord1_wrap", 0.97);
    for (u0, v0) in [(0.1, 0.1), (0.1, 0.4), (0.4, 0.1), (0.6, 0.6), (0.9, 0.9), (0.9, 0.4), (0.4, 0.9)] {
        let uv = Vec2::new(u0 * 2.0 - 0.5, v0 * 2.0 - 0.5);
        let s = uv.x.clamp(0.0, 1.0);
        let tt = {
            let f = uv.y.rem_euclid(2.0);
            if f > 1.0 {
                2.0 - f
            } else {
                f
            }
        };
        let c = colours[2 * (tt >= 0.5) as usize + (s >= 0.5) as usize];
        for f in &frames {
            assert_close(
                radiance_at(&scene, f, at_uv(u0, v0)),
                linear([c[0], c[1], c[2]]),
                0.03,
                &format!("TEXCOORD_1 {uv}"),
            );
        }
    }
}

#[test]
fn vertex_colours_multiply_the_base_colour() {
    let dir = tmp_dir("vertex_colours");
    let (mut doc, _) = floor_doc(
        json!({ "pbrMetallicRoughness": { "baseColorFactor": [1.0, 1.0, 0.5, 1.0], "metallicFactor": 0.0 } }),
    );
    // COLOR_0 as normalized unsigned bytes (VEC4): the same colour at every vertex.
    let c = [255u8, 128, 64, 255].repeat(4);
    let view = doc.view(&c, None);
    let a = doc.accessor(Some(view), UNSIGNED_BYTE, 4, "VEC4", true);
    doc.json["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = json!(a);
    let path = doc.write(&dir, "colours");
    let mut scene = load(&path).scene;
    assert_eq!(scene.meshes[0].colors.len(), 4);
    top_down(&mut scene, 40.0);
    let frames = render_both(&scene, &settings(24, 24), "vertex_colours", 0.98);
    let want = Vec3::new(1.0, 128.0 / 255.0, 64.0 / 255.0 * 0.5);
    for f in &frames {
        assert_close(radiance_at(&scene, f, Vec3::ZERO), want, 0.01, "vertex colour × base colour");
    }
}

/// A sphere (`uv_sphere` 12 × 24, radius 1) with uvs, as float arrays: positions, normals, uvs,
/// indices.
fn sphere() -> (Vec<Vec3>, Vec<Vec3>, Vec<Vec2>, Vec<u32>) {
    let (stacks, slices) = (12u32, 24u32);
    let m = uv_sphere("s", stacks, slices, 0);
    let uvs = (0..=stacks)
        .flat_map(|i| (0..=slices).map(move |j| Vec2::new(j as f32 / slices as f32, i as f32 / stacks as f32)))
        .collect();
    (m.positions.clone(), m.normals.clone(), uvs, m.indices.iter().flatten().copied().collect())
}

/// The sphere written three ways: float, KHR_mesh_quantization (u16 positions dequantized by the
/// node, i8 normals, u16 uvs) and EXT_meshopt_compression (float attributes, and quantized ones
/// with the octahedral filter on normals), each lit the same way.
fn write_sphere(dir: &std::path::Path, variant: &str) -> std::path::PathBuf {
    let (p, n, uv, idx) = sphere();
    let mut doc = Doc::new();
    let mat = doc.material(
        json!({ "pbrMetallicRoughness": { "baseColorFactor": [0.9, 0.6, 0.3, 1.0], "metallicFactor": 0.0 } }),
    );
    let count = p.len();
    let q16 = |v: f32| ((v + 1.0) * 0.5 * 65535.0).round() as u16;
    let mut node = json!({});
    let attributes = match variant {
        "float" => json!({ "POSITION": doc.vec3s(&p), "NORMAL": doc.vec3s(&n), "TEXCOORD_0": doc.vec2s(&uv) }),
        "quantized" => {
            doc.use_extension("KHR_mesh_quantization", true);
            // Positions: u16 of (p + 1)/2 (4-byte aligned elements: padded to 8 bytes).
            let pos: Vec<[u16; 4]> = p.iter().map(|v| [q16(v.x), q16(v.y), q16(v.z), 0]).collect();
            let pv = doc.view(bytemuck::cast_slice(&pos), Some(8));
            let pa = doc.accessor(Some(pv), UNSIGNED_SHORT, count, "VEC3", false);
            doc.json["accessors"][pa]["min"] = json!([0, 0, 0]);
            doc.json["accessors"][pa]["max"] = json!([65535, 65535, 65535]);
            let nrm: Vec<[i8; 4]> = n
                .iter()
                .map(|v| [(v.x * 127.0).round() as i8, (v.y * 127.0).round() as i8, (v.z * 127.0).round() as i8, 0])
                .collect();
            let nv = doc.view(bytemuck::cast_slice(&nrm), Some(4));
            let na = doc.accessor(Some(nv), BYTE, count, "VEC3", true);
            let tex: Vec<[u16; 2]> =
                uv.iter().map(|t| [(t.x * 65535.0).round() as u16, (t.y * 65535.0).round() as u16]).collect();
            let tv = doc.view(bytemuck::cast_slice(&tex), None);
            let ta = doc.accessor(Some(tv), UNSIGNED_SHORT, count, "VEC2", true);
            // The node dequantizes: p = q · 2/65535 − 1.
            let s = 2.0 / 65535.0;
            node["matrix"] = json!([s, 0, 0, 0, 0, s, 0, 0, 0, 0, s, 0, -1, -1, -1, 1]);
            json!({ "POSITION": pa, "NORMAL": na, "TEXCOORD_0": ta })
        }
        "meshopt" | "meshopt_quantized" => {
            let quantized = variant == "meshopt_quantized";
            let (pa, na, ta);
            if quantized {
                doc.use_extension("KHR_mesh_quantization", true);
                let pos: Vec<[u16; 4]> = p.iter().map(|v| [q16(v.x), q16(v.y), q16(v.z), 0]).collect();
                let enc = meshopt::encoding::encode_vertex_buffer(&pos).unwrap();
                let pv = doc.meshopt_view(&enc, count, 8, "ATTRIBUTES", "NONE");
                pa = doc.accessor(Some(pv), UNSIGNED_SHORT, count, "VEC3", false);
                let n4: Vec<[f32; 4]> = n.iter().map(|v| [v.x, v.y, v.z, 0.0]).collect();
                let oct = meshopt::encoding::encode_filter_oct::<i8>(&n4, 8);
                let enc = meshopt::encoding::encode_vertex_buffer(&oct).unwrap();
                let nv = doc.meshopt_view(&enc, count, 4, "ATTRIBUTES", "OCTAHEDRAL");
                na = doc.accessor(Some(nv), BYTE, count, "VEC3", true);
                let s = 2.0 / 65535.0;
                node["matrix"] = json!([s, 0, 0, 0, 0, s, 0, 0, 0, 0, s, 0, -1, -1, -1, 1]);
            } else {
                let enc = meshopt::encoding::encode_vertex_buffer(&p).unwrap();
                let pv = doc.meshopt_view(&enc, count, 12, "ATTRIBUTES", "NONE");
                pa = doc.accessor(Some(pv), FLOAT, count, "VEC3", false);
                let enc = meshopt::encoding::encode_vertex_buffer(&n).unwrap();
                let nv = doc.meshopt_view(&enc, count, 12, "ATTRIBUTES", "NONE");
                na = doc.accessor(Some(nv), FLOAT, count, "VEC3", false);
            }
            let enc = meshopt::encoding::encode_vertex_buffer(&uv).unwrap();
            let tv = doc.meshopt_view(&enc, count, 8, "ATTRIBUTES", "NONE");
            ta = doc.accessor(Some(tv), FLOAT, count, "VEC2", false);
            let (lo, hi) = if quantized { ([0.0; 3], [65535.0; 3]) } else { ([-1.0; 3], [1.0; 3]) };
            doc.json["accessors"][pa]["min"] = json!(lo);
            doc.json["accessors"][pa]["max"] = json!(hi);
            json!({ "POSITION": pa, "NORMAL": na, "TEXCOORD_0": ta })
        }
        _ => unreachable!(),
    };
    let ia = if variant.starts_with("meshopt") {
        let enc = meshopt::encoding::encode_index_buffer(&idx, count).unwrap();
        let iv = doc.meshopt_view(&enc, idx.len(), 4, "TRIANGLES", "NONE");
        doc.accessor(Some(iv), UNSIGNED_INT, idx.len(), "SCALAR", false)
    } else {
        doc.indices(&idx)
    };
    let mesh = doc.mesh(json!([{ "attributes": attributes, "indices": ia, "material": mat }]));
    node["mesh"] = json!(mesh);
    doc.node(node);
    doc.camera(Vec3::new(1.5, 1.2, 2.5), Vec3::ZERO, 40.0);
    doc.sun(Vec3::new(-0.4, -1.0, -0.6), 3.0);
    doc.write(dir, variant)
}

#[test]
fn quantized_and_meshopt_compressed_meshes_render_like_the_float_version() {
    let dir = tmp_dir("quantized");
    let float = load(&write_sphere(&dir, "float"));
    let s = settings(64, 64);
    let reference = render_both(&float.scene, &s, "sphere_float", 0.99);
    for variant in ["quantized", "meshopt", "meshopt_quantized"] {
        let loaded = load(&write_sphere(&dir, variant));
        assert!(loaded.ignored.is_empty(), "{variant}: {:?}", loaded.ignored);
        let (a, b) = (&float.scene.meshes[0], &loaded.scene.meshes[0]);
        // meshoptimizer's index codec may rotate a triangle's corners (keeping its winding).
        let canonical = |t: &[u32; 3]| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap();
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        };
        let same = a.indices.iter().map(canonical).eq(b.indices.iter().map(canonical));
        assert!(same, "{variant}: the same triangles with the same winding");
        let world = loaded.scene.instances[0].transform;
        for (k, (p, q)) in a.positions.iter().zip(&b.positions).enumerate() {
            let q = world.transform_point3(*q);
            let tol = if variant.contains("quantized") { 2.0 / 65535.0 } else { 0.0 };
            assert!((*p - q).abs().max_element() <= tol, "{variant}: position {k} {p} vs {q}");
        }
        for (k, (n, m)) in a.normals.iter().zip(&b.normals).enumerate() {
            let tol = if variant.contains("quantized") { 0.02 } else { 0.0 };
            assert!((*n - *m).abs().max_element() <= tol, "{variant}: normal {k} {n} vs {m}");
        }
        let frames = render_both(&loaded.scene, &s, &format!("sphere_{variant}"), 0.99);
        for (f, r) in frames.iter().zip(&reference) {
            let (close, mean) = display_agreement(&f.image, &r.image, 2);
            let want = if variant == "meshopt" { 1.0 } else { 0.99 };
            assert!(close >= want, "{variant} renders like the float mesh on {close} of the pixels (mean {mean})");
        }
    }
}

/// A white floor (half 2) and, 0.5 above it, a quad (half 0.5) whose base-colour texture is red
/// and opaque for u < ½ and transparent for u ≥ ½, `alphaMode` `mode`; lit at 45° from −x.
fn alpha_scene(dir: &std::path::Path, mode: &str) -> Scene {
    let mut doc = Doc::new();
    let white = doc.material(json!({ "pbrMetallicRoughness": { "metallicFactor": 0.0 } }));
    let cut = doc.material(json!({ "alphaMode": mode, "alphaCutoff": 0.5,
        "pbrMetallicRoughness": { "metallicFactor": 0.0, "baseColorTexture": { "index": 0 } } }));
    let mut floor = quad_primitive(&mut doc, 2.0, 0.0);
    floor["material"] = json!(white);
    let mut leaf = quad_primitive(&mut doc, 0.5, 0.5);
    leaf["material"] = json!(cut);
    let fm = doc.mesh(json!([floor]));
    let lm = doc.mesh(json!([leaf]));
    doc.node(json!({ "mesh": fm }));
    doc.node(json!({ "mesh": lm }));
    let img = image::RgbaImage::from_fn(16, 16, |x, _| {
        if x < 8 {
            image::Rgba([255, 0, 0, 255])
        } else {
            image::Rgba([0, 255, 0, 0])
        }
    });
    let im = doc.image(&img, false);
    doc.texture(im, json!({ "magFilter": 9728, "minFilter": 9728 }));
    let path = doc.write(dir, mode);
    let mut scene = load(&path).scene;
    scene.camera = Camera { eye: Vec3::new(0.0, 3.0, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 60.0 };
    scene.punctual_lights = vec![PunctualLight::directional(Vec3::new(1.0, -1.0, 0.0), Vec3::ONE, PI)];
    scene
}

#[test]
fn an_alpha_mask_cuts_out_primary_and_shadow_rays_on_both_back_ends() {
    let dir = tmp_dir("alpha");
    let s = settings(64, 64);
    let lit = std::f32::consts::FRAC_1_SQRT_2; // E cos 45° / π for albedo 1
    let masked = alpha_scene(&dir, "MASK");
    assert!(masked.materials[1].is_masked());
    assert!(ShadingFeatures::of(&masked).alpha_mask);
    let frames = render_both(&masked, &s, "alpha_mask", 0.99);
    let cases = [
        (Vec3::new(-0.25, 0.5, 0.0), Vec3::new(lit, 0.0, 0.0), "the opaque half of the quad"),
        (Vec3::new(0.25, 0.0, 0.0), Vec3::ZERO, "the floor seen through the cut-out, in the opaque half's shadow"),
        (Vec3::new(0.75, 0.0, 0.0), Vec3::splat(lit), "the floor lit through the cut-out half"),
        (Vec3::new(-1.0, 0.0, 0.0), Vec3::splat(lit), "the floor beside the quad"),
        (Vec3::new(0.25, 0.0, 0.8), Vec3::splat(lit), "the floor beyond the quad"),
    ];
    for f in &frames {
        for (p, want, what) in cases {
            assert_close(radiance_at(&masked, f, p), want, 0.02, what);
        }
    }
    // Opaque, the same quad hides the floor and shadows all of [0.5, 1.0].
    let opaque = alpha_scene(&dir, "OPAQUE");
    assert!(!ShadingFeatures::of(&opaque).alpha_mask, "opaque scenes do not compile the alpha test");
    let frames = render_both(&opaque, &s, "alpha_opaque", 0.99);
    for f in &frames {
        assert_close(
            radiance_at(&opaque, f, Vec3::new(0.25, 0.5, 0.0)),
            Vec3::new(0.0, lit, 0.0),
            0.02,
            "opaque quad's right half",
        );
        assert_close(radiance_at(&opaque, f, Vec3::new(0.75, 0.0, 0.0)), Vec3::ZERO, 0.02, "opaque quad's shadow");
    }
    // BLEND is approximated as a cut-out at 0.5, and says so.
    let dir2 = tmp_dir("alpha_blend");
    let blend = alpha_scene(&dir2, "BLEND");
    assert_eq!(blend.materials[1].alpha_mode, AlphaMode::Mask { cutoff: 0.5 });
}

#[test]
fn a_lines_primitive_beside_triangles_is_skipped_with_a_note() {
    let dir = tmp_dir("lines");
    let (mut doc, _) = floor_doc(json!({ "pbrMetallicRoughness": { "metallicFactor": 0.0 } }));
    let pa = doc.vec3s(&[Vec3::new(-1.0, 0.5, 0.0), Vec3::new(1.0, 0.5, 0.0)]);
    doc.json["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "attributes": { "POSITION": pa }, "mode": 1 }));
    let pb = doc.vec3s(&[Vec3::ZERO]);
    let points = doc.mesh(json!([{ "attributes": { "POSITION": pb }, "mode": 0 }]));
    doc.node(json!({ "mesh": points }));
    let path = doc.write(&dir, "lines");
    let loaded = load(&path);
    let ignored = loaded.ignored.join("\n");
    assert!(
        ignored.contains("LINES primitives skipped (only triangles are drawn): meshes[0].primitives[1]"),
        "{ignored}"
    );
    assert!(ignored.contains("POINTS primitives skipped"), "{ignored}");
    assert_eq!(loaded.scene.meshes.len(), 1);
    let mut scene = loaded.scene;
    top_down(&mut scene, 40.0);
    let frames = render_both(&scene, &settings(24, 24), "lines", 0.99);
    assert_close(radiance_at(&scene, &frames[0], Vec3::ZERO), Vec3::ONE, 0.01, "the triangles render");
    // Only lines: nothing to render, said clearly.
    let mut doc = Doc::new();
    let pa = doc.vec3s(&[Vec3::ZERO, Vec3::X]);
    let m = doc.mesh(json!([{ "attributes": { "POSITION": pa }, "mode": 1 }]));
    doc.node(json!({ "mesh": m }));
    let err = format!("{:#}", load_scene(&doc.write(&dir, "only_lines")).unwrap_err());
    assert!(err.contains("nothing to render (LINES primitives skipped (only triangles are drawn))"), "{err}");
}

fn trisample(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_trisample")).args(args).output().expect("run trisample")
}

#[test]
fn render_lights_a_light_less_file_and_says_so_and_what_it_ignored() {
    let dir = tmp_dir("cli_rig");
    let mut doc = Doc::new();
    floor_and_cube(&mut doc);
    doc.json["animations"] = json!([{ "channels": [], "samplers": [] }]);
    let path = doc.write(&dir, "lightless");
    let out = dir.join("out.png");
    let o = trisample(&[
        "render",
        "--scene",
        path.to_str().unwrap(),
        "--json",
        "--validate",
        "--width",
        "48",
        "--height",
        "36",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("warning: 'lightless' has no lights of its own: lit by the default rig"), "{stderr}");
    assert!(stderr.contains("ignored: 1 animations ignored"), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["lighting"]["lights"], "default rig");
    assert_eq!(v["lighting"]["background"], "sky");
    assert_eq!(v["ignored"], json!(["1 animations ignored"]));
    assert_eq!(v["exposure"]["auto"], true);
    assert_eq!(v["exposure"]["value"], 1.0);
    assert_eq!(v["validation_messages"], 0);
    let img = image::open(&out).unwrap().to_rgb8();
    let mean: f64 =
        img.pixels().map(|p| lum([p[0], p[1], p[2], 255])).sum::<f64>() / f64::from(img.width() * img.height());
    assert!(mean > 60.0, "not black: mean luminance {mean}");
    // --lights scene: black but for the sky... nothing lights it, and it says so.
    let o = trisample(&[
        "render",
        "--scene",
        path.to_str().unwrap(),
        "--lights",
        "scene",
        "--width",
        "16",
        "--height",
        "12",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && stderr.contains("has no lights and --lights scene"), "{stderr}");
}

#[test]
fn a_y_up_floor_is_framed_from_above_with_the_floor_in_the_lower_part() {
    let dir = tmp_dir("framing");
    let mut doc = Doc::new();
    floor_and_cube(&mut doc);
    let path = doc.write(&dir, "floor");
    let mut loaded = load(&path);
    assert_eq!(loaded.camera_source, "default framing camera");
    let c = loaded.scene.camera.clone();
    assert!(
        c.eye.y > c.target.y + 0.5 && c.eye.z > c.target.z && c.eye.x > c.target.x,
        "an elevated front-right view: {c:?}"
    );
    let f = (c.target - c.eye).normalize();
    assert!(f.y < -0.2 && f.y > -0.6, "looks down between ~12° and ~37°: {f}");
    apply_lighting(&mut loaded.scene, LightsChoice::Default, BackgroundChoice::Color(Vec3::ZERO));
    let (w, h) = (64u32, 64u32);
    let frames = render_both(&loaded.scene, &settings(w, h), "framing", 0.98);
    let img = &frames[0].image;
    let covered = |y0: u32, y1: u32| {
        let n =
            (y0..y1).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| lum(img.pixel(x, y)) > 20.0).count();
        n as f64 / f64::from((y1 - y0) * w)
    };
    let (bottom, top) = (covered(h * 2 / 3, h - 2), covered(0, h / 4));
    assert!(bottom > 0.6, "the floor fills the lower part: {bottom:.2} of the bottom third");
    assert_eq!(top, 0.0, "the top quarter is background (sky)");
}

#[test]
fn sparse_and_zero_filled_accessors_are_read() {
    let dir = tmp_dir("sparse");
    let (mut doc, _) = floor_doc(json!({}));
    // Vertex 2 of the floor moved up by a sparse substitution.
    let idx = doc.view(bytemuck::cast_slice(&[2u16, 0]), None);
    let val = doc.view(bytemuck::cast_slice(&[1.0f32, 0.25, 1.0]), None);
    doc.json["accessors"][0]["sparse"] = json!({ "count": 1, "indices": { "bufferView": idx, "componentType": UNSIGNED_SHORT }, "values": { "bufferView": val } });
    // A second mesh whose positions are all sparse over zeros.
    let idx3 = doc.view(bytemuck::cast_slice(&[0u32, 1, 2]), None);
    let val3 = doc.view(bytemuck::cast_slice(&[0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]), None);
    let a = doc.accessor(None, FLOAT, 3, "VEC3", false);
    doc.json["accessors"][a]["sparse"] = json!({ "count": 3, "indices": { "bufferView": idx3, "componentType": UNSIGNED_INT }, "values": { "bufferView": val3 } });
    doc.json["accessors"][a]["min"] = json!([0, 0, 0]);
    doc.json["accessors"][a]["max"] = json!([1, 1, 0]);
    let m = doc.mesh(json!([{ "attributes": { "POSITION": a } }]));
    doc.node(json!({ "mesh": m }));
    let scene = load(&doc.write(&dir, "sparse")).scene;
    assert_eq!(scene.meshes[0].positions[2], Vec3::new(1.0, 0.25, 1.0));
    assert_eq!(scene.meshes[0].positions[1], Vec3::new(1.0, 0.0, -1.0), "untouched");
    assert_eq!(scene.meshes[1].positions, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    // Out-of-range and unordered sparse indices are errors naming the accessor.
    let mut bad = doc.json.clone();
    bad["accessors"][0]["sparse"]["count"] = json!(9);
    let d2 = Doc { json: bad, bin: doc.bin.clone(), fallback: 0 };
    let err = format!("{:#}", load_scene(&d2.write(&dir, "bad")).unwrap_err());
    assert!(err.contains("(accessors[0]): sparse.count 9 must be in [1, count 4]"), "{err}");
}

#[test]
fn mesh_gpu_instancing_places_one_copy_per_instance() {
    let dir = tmp_dir("instancing");
    let (mut doc, node) = floor_doc(json!({}));
    let t = doc.floats(&[0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 3.0], "VEC3");
    let q = glam::Quat::from_rotation_y(PI / 2.0).to_array();
    let r = doc.floats(&[[0.0, 0.0, 0.0, 1.0], q, [0.0, 0.0, 0.0, 1.0]].concat(), "VEC4");
    let sc = doc.floats(&[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5], "VEC3");
    doc.json["nodes"][node]["translation"] = json!([0.0, 1.0, 0.0]);
    doc.json["nodes"][node]["extensions"] =
        json!({ "EXT_mesh_gpu_instancing": { "attributes": { "TRANSLATION": t, "ROTATION": r, "SCALE": sc } } });
    doc.use_extension("EXT_mesh_gpu_instancing", true);
    let loaded = load(&doc.write(&dir, "instances"));
    assert!(loaded.ignored.is_empty(), "{:?}", loaded.ignored);
    let scene = loaded.scene;
    assert_eq!(scene.instances.len(), 3);
    assert!(scene.instances.iter().all(|i| i.mesh == 0), "one mesh, instanced");
    let corner = |i: usize| scene.instances[i].transform.transform_point3(Vec3::new(1.0, 0.0, 1.0));
    assert!((corner(0) - Vec3::new(1.0, 1.0, 1.0)).length() < 1e-5, "{}", corner(0));
    assert!((corner(1) - Vec3::new(4.0, 1.0, -1.0)).length() < 1e-5, "rotated 90° about y: {}", corner(1));
    assert!((corner(2) - Vec3::new(0.5, 1.0, 3.5)).length() < 1e-5, "scaled by ½: {}", corner(2));
    assert_eq!(scene_info(&scene, &[]).triangles, 6);
}

#[test]
fn strips_fans_and_the_scene_index() {
    let dir = tmp_dir("strips");
    let mut doc = Doc::new();
    let p = doc.vec3s(&[
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 1.0),
    ]);
    let strip = doc.mesh(json!([{ "attributes": { "POSITION": p }, "mode": 5 }]));
    let fan = doc.mesh(json!([{ "attributes": { "POSITION": p }, "mode": 6 }]));
    let a = doc.node(json!({ "mesh": strip }));
    let b = doc.json["nodes"].as_array().unwrap().len();
    doc.json["nodes"].as_array_mut().unwrap().push(json!({ "mesh": fan, "name": "fan" }));
    doc.json["scenes"] = json!([{ "nodes": [a] }, { "name": "second", "nodes": [b] }]);
    let path = doc.write(&dir, "strips");
    let first = load(&path);
    assert_eq!(first.scene.meshes[0].indices, [[0, 1, 2], [1, 3, 2]], "glTF: triangle i is (i, i+1+i%2, i+2−i%2)");
    assert!(
        first
            .ignored
            .iter()
            .any(|i| i.contains("scenes other than scenes[0] ignored (2 scenes in the file; --scene-index picks one)")),
        "{:?}",
        first.ignored
    );
    // Both strip triangles face the same way (+y here).
    let m = &first.scene.meshes[0];
    for t in &m.indices {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        assert!((b - a).cross(c - a).y > 0.0, "strip triangle {t:?} keeps the winding");
    }
    let second = load_scene_with(&path, &LoadOptions { scene: Some(1), ..Default::default() }).unwrap();
    assert_eq!(second.scene.name, "second");
    assert_eq!(second.scene.meshes[0].indices, [[1, 2, 0], [2, 3, 0]], "fan");
    let err =
        format!("{:#}", load_scene_with(&path, &LoadOptions { scene: Some(5), ..Default::default() }).unwrap_err());
    assert!(err.contains("scene index 5 out of range: the file has 2 scenes"), "{err}");
}

#[test]
fn draco_and_broken_images_are_explained_and_scene_info_still_describes_the_file() {
    let dir = tmp_dir("draco");
    let (mut doc, _) = floor_doc(json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }));
    let v = doc.view(b"not an image at all", None);
    doc.json["images"] = json!([{ "bufferView": v, "mimeType": "image/png", "name": "broken" }]);
    doc.json["textures"] = json!([{ "source": 0 }]);
    let path = doc.write(&dir, "broken_image");
    let loaded = load(&path);
    assert!(loaded.scene.materials[0].base_color_texture.is_none());
    let ignored = loaded.ignored.join("\n");
    assert!(
        ignored.contains("images[0] (textures[0].source) unusable, drawn without it: cannot decode the image"),
        "{ignored}"
    );
    // Draco required: a clear error with the way out, and scene-info still says what is there.
    doc.use_extension("KHR_draco_mesh_compression", true);
    let path = doc.write(&dir, "draco");
    let err = format!("{:#}", load_scene(&path).unwrap_err());
    assert!(
        err.contains("KHR_draco_mesh_compression: Draco-compressed meshes are not supported")
            && err.contains("gltf-transform"),
        "{err}"
    );
    let o = trisample(&["scene-info", path.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(!o.status.success());
    assert!(
        stdout.contains("meshes     1 (1 primitives: 1 TRIANGLES)")
            && stdout.contains("extensions required KHR_draco_mesh_compression"),
        "{stdout}"
    );
    assert!(stdout.contains("cannot be rendered: ") && stdout.contains("gltf-transform"), "{stdout}");
    let o = trisample(&["scene-info", path.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["renderable"], false);
    assert_eq!(v["file"]["meshes"], 1);
}

#[test]
fn a_bright_sun_is_exposed_down_to_the_rig_level() {
    let dir = tmp_dir("exposure");
    let mut doc = Doc::new();
    floor_and_cube(&mut doc);
    doc.sun(Vec3::new(-0.3, -1.0, -0.4), 6830.0);
    let scene = load(&doc.write(&dir, "sun")).scene;
    assert!(has_own_lights(&scene));
    let e = auto_exposure(&scene);
    assert!((e.illuminance - 6830.0).abs() < 1.0, "a directional light meters its lux: {}", e.illuminance);
    assert!((f64::from(e.exposure) - e.reference / 6830.0).abs() < 1e-6, "{e:?}");
    // Rendered at that exposure, the floor looks as bright as under the rig.
    let mut rig = scene.clone();
    apply_lighting(&mut rig, LightsChoice::Default, BackgroundChoice::Auto);
    let mean = |sc: &Scene, exposure: f32| {
        let mut r = renderer(trisample::render::BackendChoice::Bvh, sc.clone());
        let f = r.render(&RenderSettings { exposure, ..settings(32, 32) }).unwrap();
        let floor: Vec<f64> = f.image.pixels.iter().map(|&p| lum(p)).filter(|&l| l > 30.0).collect();
        floor.iter().sum::<f64>() / floor.len().max(1) as f64
    };
    let (sun, ours) = (mean(&scene, e.exposure), mean(&rig, 1.0));
    assert!((sun - ours).abs() < 0.25 * ours, "sun-lit at auto exposure {sun:.1} vs rig-lit {ours:.1}");
    // The Cornell box is dimmer than the rig by less than the tolerance: it keeps exposure 1.
    assert_eq!(auto_exposure(&cornell_box()).exposure, 1.0);
}

#[test]
fn the_benchmark_interior_is_sponza_class_and_round_trips_through_gltf() {
    let scene = interior_scene();
    scene.validate().unwrap();
    let info = scene_info(&scene, &[]);
    assert!(info.triangles >= 250_000, "{} triangles", info.triangles);
    assert!(scene.textures.len() >= 5, "textured: {} textures", scene.textures.len());
    assert!(scene.materials.iter().any(|m| m.is_masked() && m.base_color_texture.is_some()), "alpha-masked foliage");
    assert!(scene.materials.iter().any(|m| m.normal_texture.is_some()), "a normal map");
    assert!(
        scene.punctual_lights.len() >= 3 && info.lights > 0,
        "several lights: {} punctual, {} emissive triangles",
        scene.punctual_lights.len(),
        info.lights
    );
    let f = ShadingFeatures::of(&scene);
    assert!(f.alpha_mask && f.normal_maps && f.textures && f.punctual && f.emission, "{f:?}");
    // Written as glTF it loads back with everything that matters.
    let dir = tmp_dir("interior");
    let path = dir.join("interior.glb");
    write_gltf(&scene, &path).unwrap();
    let loaded = load(&path);
    assert!(loaded.ignored.is_empty(), "{:?}", loaded.ignored);
    let back = &loaded.scene;
    assert_eq!(scene_info(back, &[]).triangles, info.triangles);
    assert_eq!(back.textures.len(), scene.textures.len());
    assert_eq!(back.textures[5].rgba8, scene.textures[5].rgba8, "PNG is lossless");
    for (a, b) in scene.materials.iter().zip(&back.materials) {
        assert_eq!(
            (a.alpha_mode, a.base_color_texture.is_some(), a.normal_texture.is_some()),
            (b.alpha_mode, b.base_color_texture.is_some(), b.normal_texture.is_some()),
            "{}",
            a.name
        );
    }
    assert_eq!(back.punctual_lights.len(), scene.punctual_lights.len());
    // It renders on both back-ends (a small frame: 262k triangles on lavapipe), lit, and the
    // foliage's cut-outs let the floor show through.
    let frames = render_both(back, &settings(48, 27), "interior", 0.95);
    let mean: f64 = frames[0].image.pixels.iter().map(|&p| lum(p)).sum::<f64>() / frames[0].image.pixels.len() as f64;
    assert!(mean > 25.0, "lit: mean luminance {mean}");
}

#[test]
fn approximated_extensions_load_with_a_note_even_when_required() {
    let dir = tmp_dir("approximated");
    let (mut doc, _) = floor_doc(json!({ "extensions": { "KHR_materials_pbrSpecularGlossiness": {
        "diffuseFactor": [0.2, 0.4, 0.6, 1.0], "glossinessFactor": 0.75 } } }));
    for ext in ["KHR_materials_pbrSpecularGlossiness", "KHR_materials_unlit", "KHR_materials_variants"] {
        doc.use_extension(ext, true);
    }
    doc.json["animations"] =
        json!([{ "channels": [{ "sampler": 0, "target": { "path": "pointer" } }], "samplers": [] }]);
    let loaded = load(&doc.write(&dir, "approximated"));
    let m = &loaded.scene.materials[0];
    assert_eq!((m.base_color, m.reflectance, m.roughness), (Vec3::new(0.2, 0.4, 0.6), 0.0, 0.25));
    let ignored = loaded.ignored.join("\n");
    for want in [
        "KHR_materials_pbrSpecularGlossiness approximated",
        "KHR_materials_unlit approximated",
        "KHR_materials_variants approximated",
        "1 animations ignored",
    ] {
        assert!(ignored.contains(want), "lacks '{want}':\n{ignored}");
    }
}

#[test]
fn lights_and_background_choices() {
    let dir = tmp_dir("choices");
    let mut doc = Doc::new();
    floor_and_cube(&mut doc);
    doc.sun(Vec3::new(0.0, -1.0, -0.5), 30.0);
    let base = load(&doc.write(&dir, "sun")).scene;
    // auto: the file has a light, so no rig and the file's (black) background.
    let mut s = base.clone();
    let l = apply_lighting(&mut s, LightsChoice::Auto, BackgroundChoice::Auto);
    assert_eq!((l.lights.as_str(), l.background.as_str(), s.punctual_lights.len()), ("scene", "scene", 1));
    assert!(s.sky.is_none() && l.warnings.is_empty());
    // default: the rig instead of the file's punctual light, exposure 1.
    let mut s = base.clone();
    let l = apply_lighting(&mut s, LightsChoice::Default, BackgroundChoice::Auto);
    assert_eq!((l.lights.as_str(), l.background.as_str(), s.punctual_lights.len()), ("default rig", "sky", 1));
    assert_eq!(s.punctual_lights[0].intensity, default_rig(&s).0.intensity);
    assert_eq!(auto_exposure(&s).exposure, 1.0);
    // both: the rig scaled to meter like the file's 30 lux sun.
    let mut s = base.clone();
    let l = apply_lighting(&mut s, LightsChoice::Both, BackgroundChoice::Color(Vec3::splat(0.1)));
    assert_eq!(s.punctual_lights.len(), 2);
    let rig = auto_exposure(&{
        let mut r = base.clone();
        apply_lighting(&mut r, LightsChoice::Default, BackgroundChoice::Auto);
        r
    });
    assert!((f64::from(l.rig_scale) - 30.0 / rig.reference).abs() < 1e-3, "rig × {}", l.rig_scale);
    assert_eq!(l.background, "0.1, 0.1, 0.1");
    let sky = s.sky.unwrap();
    assert!(!sky.visible, "the rig's sky lights the scene but the background is the colour");
    assert_eq!(s.background, Vec3::splat(0.1));
    // --background parsing.
    assert_eq!("sky".parse::<BackgroundChoice>(), Ok(BackgroundChoice::Sky));
    assert_eq!("0.5, 1, 2".parse::<BackgroundChoice>(), Ok(BackgroundChoice::Color(Vec3::new(0.5, 1.0, 2.0))));
    assert!("1,2".parse::<BackgroundChoice>().unwrap_err().contains("three finite non-negative numbers"));
    assert!("purple".parse::<BackgroundChoice>().is_err());
}

/// A file whose only light is an emitter inside a closed, opaque shell (a sky lantern's candle)
/// is black outside under its own lights. `--lights auto` sees that before rendering (the host
/// probe finds them reaching none of the view) and adds the rig, saying so in the warnings on
/// stderr and in the JSON; `--lights scene` keeps the file's lights and `render` flags the black
/// frame; with `--lights both` there is nothing to say.
#[test]
fn a_frame_black_under_the_files_own_lights_gets_the_rig() {
    let dir = tmp_dir("cli_dark");
    let mut candle = uv_sphere("candle", 8, 12, 1);
    candle.positions.iter_mut().for_each(|p| *p *= 0.2);
    let scene = Scene {
        name: "lantern".into(),
        meshes: vec![uv_sphere("shell", 16, 24, 0), candle],
        instances: (0..2).map(|mesh| Instance { mesh, transform: glam::Mat4::IDENTITY }).collect(),
        materials: vec![Material::diffuse("shell", Vec3::splat(0.8)), emitter(20.0)],
        camera: Camera { eye: Vec3::new(0.0, 0.0, 4.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 40.0 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        textures: Vec::new(),
        sky: None,
    };
    let path = dir.join("lantern.gltf");
    write_gltf_with(&scene, &path, BufferMode::Embedded).unwrap();
    let out = dir.join("out.png");
    let run = |lights: &str| {
        let args = ["render", "--scene", path.to_str().unwrap(), "--lights", lights, "--json", "--width", "32"];
        let o = trisample(&[&args[..], &["--height", "24", "--out", out.to_str().unwrap()]].concat());
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{stderr}");
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let img = image::open(&out).unwrap().to_rgb8();
        let lit = img.pixels().filter(|p| p.0.iter().any(|&c| c > 5)).count() as f64 / f64::from(32 * 24);
        (stderr, v["lighting"].clone(), lit)
    };
    let (stderr, lighting, lit) = run("auto");
    let warnings = lighting["warnings"].to_string();
    for text in [&stderr, &warnings] {
        assert!(text.contains("the file's own lights reach 0.0 % of what the camera sees"), "{text}");
        assert!(text.contains("lit by the default rig as well"), "{text}");
        assert!(!text.contains("is black"), "{text}");
    }
    assert_eq!(lighting["lights"], "scene + default rig");
    assert_eq!(lighting["own_light_reach"], 0.0);
    // The shell fills most of the 40° view (radius 1 at distance 4).
    assert!(lit > 0.3, "auto: {lit} of the frame lit");
    let (stderr, lighting, lit) = run("scene");
    let warnings = lighting["warnings"].to_string();
    for text in [&stderr, &warnings] {
        assert!(text.contains("of the frame is black under the file's own lights"), "{text}");
        assert!(text.contains("--lights both adds the default rig"), "{text}");
    }
    assert_eq!((lighting["lights"].as_str(), lit), (Some("scene"), 0.0));
    let (stderr, lighting, _) = run("both");
    assert!(!stderr.contains("is black") && !lighting.to_string().contains("is black"), "{stderr}");
}
