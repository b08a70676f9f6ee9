//! glTF loading end to end: the committed scenes load and match their generators, a written
//! scene reads back exactly (.gltf embedded, .gltf + .bin, .glb), the Cornell box from glTF
//! renders bit-identically to the built-in one on both back-ends, the checker scene renders,
//! and a hand-written file with a node hierarchy, instancing and a camera puts its objects
//! where the transforms say. `TRISAMPLE_WRITE_SCENES=1` rewrites scenes/*.gltf first.

mod common;

use common::*;
use glam::{Mat4, Quat, Vec2, Vec3};
use serde_json::json;
use std::path::{Path, PathBuf};
use trisample::render::RenderSettings;
use trisample::scene::*;

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// A fresh folder under the target's temporary folder.
fn tmp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gltf").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn forward(c: &Camera) -> Vec3 {
    (c.target - c.eye).normalize()
}

/// The camera's up as the renderer uses it: orthogonalised against the view direction.
fn true_up(c: &Camera) -> Vec3 {
    let right = forward(c).cross(c.up).normalize();
    right.cross(forward(c))
}

/// Geometry, materials, instances, camera (as the renderer sees it) and background agree
/// within `tol` (0: bit-exact).
fn assert_same_scene(a: &Scene, b: &Scene, tol: f32) {
    let close = |x: f32, y: f32| (x - y).abs() <= tol * x.abs().max(y.abs()).max(1.0);
    let close3 = |x: Vec3, y: Vec3| (0..3).all(|k| close(x[k], y[k]));
    assert_eq!(a.meshes.len(), b.meshes.len(), "mesh count");
    for (m, (p, q)) in a.meshes.iter().zip(&b.meshes).enumerate() {
        assert_eq!(p.name, q.name, "meshes[{m}] name");
        assert_eq!(p.indices, q.indices, "meshes[{m}] indices");
        assert_eq!(p.material, q.material, "meshes[{m}] material");
        assert_eq!(p.positions.len(), q.positions.len(), "meshes[{m}] vertex count");
        assert!(p.positions.iter().zip(&q.positions).all(|(x, y)| close3(*x, *y)), "meshes[{m}] positions");
        assert_eq!(p.normals.len(), q.normals.len(), "meshes[{m}] normal count");
        assert!(p.normals.iter().zip(&q.normals).all(|(x, y)| close3(*x, *y)), "meshes[{m}] normals");
    }
    assert_eq!(a.instances.len(), b.instances.len(), "instance count");
    for (i, (p, q)) in a.instances.iter().zip(&b.instances).enumerate() {
        assert_eq!(p.mesh, q.mesh, "instances[{i}] mesh");
        let (x, y) = (p.transform.to_cols_array(), q.transform.to_cols_array());
        assert!(x.iter().zip(&y).all(|(s, t)| close(*s, *t)), "instances[{i}] transform {x:?} vs {y:?}");
    }
    assert_eq!(a.materials.len(), b.materials.len(), "material count");
    for (i, (p, q)) in a.materials.iter().zip(&b.materials).enumerate() {
        let ok = p.name == q.name
            && close3(p.base_color, q.base_color)
            && close3(p.emittance, q.emittance)
            && close(p.roughness, q.roughness)
            && close(p.reflectance, q.reflectance)
            && close(p.transparency, q.transparency)
            && close(p.ior, q.ior)
            && p.double_sided == q.double_sided;
        assert!(ok, "materials[{i}]: {p:?} vs {q:?}");
    }
    let (c, d) = (&a.camera, &b.camera);
    assert!(close3(c.eye, d.eye), "camera eye {} vs {}", c.eye, d.eye);
    assert!(close3(forward(c), forward(d)), "camera direction {} vs {}", forward(c), forward(d));
    assert!(close3(true_up(c), true_up(d)), "camera up {} vs {}", c.up, d.up);
    assert!(close(c.fov_y_deg, d.fov_y_deg), "camera fov {} vs {}", c.fov_y_deg, d.fov_y_deg);
    assert!(close3(a.background, b.background), "background");
}

#[test]
fn committed_scenes_match_their_generators() {
    let write = std::env::var_os("TRISAMPLE_WRITE_SCENES").is_some();
    for (file, scene) in [("cornell.gltf", cornell_box()), ("checker.gltf", checker_scene())] {
        let path = scenes_dir().join(file);
        if write {
            write_gltf(&scene, &path).unwrap();
        }
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(size < 1 << 20, "{file}: {size} bytes, keep committed scenes under 1 MB");
        let loaded = load_scene(&path).unwrap_or_else(|e| panic!("{e:#}"));
        // 1e-6: the committed files were written on some machine's libm (the sphere's sin/cos);
        // on the same machine the match is exact.
        assert_same_scene(&loaded, &scene, 1e-6);
    }
}

#[test]
fn every_scene_in_scenes_loads_and_validates() {
    let mut seen = 0;
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !matches!(ext, "gltf" | "glb") {
            continue;
        }
        let loaded = load_scene_with(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
        loaded.scene.validate().unwrap();
        let info = loaded.info();
        assert!(info.triangles > 0 && info.lights > 0, "{}: {info}", path.display());
        assert!(loaded.ignored.is_empty(), "{}: ignored {:?}", path.display(), loaded.ignored);
        seen += 1;
    }
    assert!(seen >= 2, "scenes/ should hold cornell.gltf and checker.gltf");
}

#[test]
fn written_scenes_read_back_exactly_in_every_container() {
    let dir = tmp_dir("round_trip");
    let mut instanced = checker_scene();
    // A second placement of the mirror sphere: instancing must survive the round trip.
    instanced.instances.push(Instance { mesh: 2, transform: Mat4::from_translation(Vec3::new(3.0, 0.6, -3.0)) });
    // glTF doubleSided (an emitter emitting from both sides) survives it too.
    let sun = instanced.materials.iter_mut().find(|m| m.is_emissive()).unwrap();
    sun.double_sided = true;
    for (name, scene) in [("cornell", cornell_box()), ("checker", instanced)] {
        for (file, mode) in [
            (format!("{name}.gltf"), BufferMode::Embedded),
            (format!("{name} ext.gltf"), BufferMode::External),
            (format!("{name}.glb"), BufferMode::Auto),
        ] {
            let path = dir.join(&file);
            write_gltf_with(&scene, &path, mode).unwrap();
            let loaded = load_scene(&path).unwrap_or_else(|e| panic!("{file}: {e:#}"));
            assert_same_scene(&loaded, &scene, 0.0);
            assert_eq!(loaded.camera.eye.to_array().map(f32::to_bits), scene.camera.eye.to_array().map(f32::to_bits));
        }
        assert!(dir.join(format!("{name} ext.bin")).exists(), "external buffer written beside the .gltf");
    }
}

#[test]
fn scene_info_reports_counts_features_and_ignored() {
    let cornell = scene_info(&cornell_box(), &[]);
    assert_eq!((cornell.meshes, cornell.instances, cornell.triangles, cornell.lights), (8, 8, 32, 2));
    assert_eq!(cornell.materials, 4);
    assert_eq!(cornell.features_used, ["emissive", "vertex normals"]);
    let loaded = load_scene_with(&scenes_dir().join("checker.gltf"), &LoadOptions::default()).unwrap();
    let info = loaded.info();
    assert_eq!(info.cameras, 1);
    for f in ["emissive", "reflection", "transparency", "roughness", "vertex normals"] {
        assert!(info.features_used.iter().any(|x| x == f), "checker lacks feature {f}: {:?}", info.features_used);
    }
    assert_eq!(info.lights, 2);
    let text = info.to_string();
    assert!(text.contains("triangles") && text.contains("ignored    none"), "{text}");
    let json = serde_json::to_value(&info).unwrap();
    assert_eq!(json["triangles"], info.triangles);

    // A file using what the renderer cannot do: it loads, and scene-info lists each thing.
    let dir = tmp_dir("ignored");
    let path = dir.join("ignored.gltf");
    let mut doc = one_triangle_doc(&dir);
    doc["extensionsUsed"] = json!(["KHR_lights_punctual", "EXT_made_up", "KHR_materials_ior"]);
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": 0, "texCoord": 1 });
    doc["materials"][0]["normalTexture"] = json!({ "index": 0 });
    doc["textures"] = json!([{ "source": 0 }]);
    doc["images"] = json!([{ "uri": "wood.png" }]);
    doc["animations"] = json!([{ "channels": [], "samplers": [] }]);
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    let loaded = load_scene_with(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    let ignored = loaded.ignored.join("\n");
    for want in [
        "EXT_made_up ignored",
        "images[0] (textures[0].source) unusable, drawn without it",
        "cannot read uri 'wood.png'",
        "1 animations ignored",
    ] {
        assert!(ignored.contains(want), "ignored list lacks '{want}':\n{ignored}");
    }
    assert!(!ignored.contains("KHR_materials_ior"), "a supported extension is not ignored:\n{ignored}");
    assert!(!ignored.contains("KHR_lights_punctual"), "punctual lights are supported:\n{ignored}");
}

/// A one-triangle glTF (emissive, with an external `tri.bin` written into `dir`) to edit.
fn one_triangle_doc(dir: &Path) -> serde_json::Value {
    let light = Material { emittance: Vec3::ONE, ..Material::diffuse("tri", Vec3::splat(0.5)) };
    let scene = Scene {
        textures: Vec::new(),
        name: "tri".into(),
        meshes: vec![Mesh {
            name: "tri".into(),
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: Vec::new(),
            indices: vec![[0, 1, 2]],
            material: 0,
            ..Default::default()
        }],
        instances: vec![Instance { mesh: 0, transform: Mat4::IDENTITY }],
        materials: vec![light],
        camera: Camera {
            eye: Vec3::new(0.3, 0.3, 3.0),
            target: Vec3::new(0.3, 0.3, 0.0),
            up: Vec3::Y,
            fov_y_deg: 40.0,
        },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    };
    let path = dir.join("tri.gltf");
    write_gltf_with(&scene, &path, BufferMode::External).unwrap();
    serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap()
}

#[test]
fn primitives_become_meshes_and_get_the_default_material() {
    let dir = tmp_dir("primitives");
    let mut doc = one_triangle_doc(&dir);
    // A second primitive: non-indexed, without a material.
    let mut second = doc["meshes"][0]["primitives"][0].clone();
    let prim = second.as_object_mut().unwrap();
    prim.remove("indices");
    prim.remove("material");
    doc["meshes"][0]["primitives"].as_array_mut().unwrap().push(second);
    // The mesh placed twice.
    let n = doc["nodes"].as_array().unwrap().len();
    doc["nodes"].as_array_mut().unwrap().push(json!({ "mesh": 0, "translation": [0.0, 0.0, -1.0] }));
    doc["scenes"][0]["nodes"].as_array_mut().unwrap().push(json!(n));
    let path = dir.join("prims.gltf");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    let scene = load_scene(&path).unwrap_or_else(|e| panic!("{e:#}"));
    let names: Vec<&str> = scene.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["tri.0", "tri.1"]);
    assert_eq!(scene.meshes[1].indices, [[0, 1, 2]], "non-indexed: vertices in order");
    assert_eq!(scene.instances.iter().map(|i| i.mesh).collect::<Vec<_>>(), [0, 1, 0, 1]);
    assert_eq!(scene.materials.len(), 2);
    assert_eq!(scene.meshes[1].material, 1);
    assert_eq!(scene.materials[1], Material::diffuse("default", Vec3::splat(0.8)));
    let moved = scene.instances[2].transform.transform_point3(Vec3::ZERO);
    assert_eq!(moved, Vec3::new(0.0, 0.0, -1.0));
}

#[test]
fn default_camera_frames_the_bounding_box() {
    let dir = tmp_dir("default_camera");
    let mut doc = one_triangle_doc(&dir);
    let obj = doc.as_object_mut().unwrap();
    obj.remove("cameras");
    let nodes = obj["nodes"].as_array_mut().unwrap();
    nodes.retain(|n| n.get("camera").is_none());
    doc["scenes"][0]["nodes"] = json!([0]);
    let path = dir.join("nocam.gltf");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    let loaded = load_scene_with(&path, &LoadOptions::default()).unwrap();
    let c = &loaded.scene.camera;
    assert_eq!(loaded.camera_source, "default framing camera");
    assert_eq!(loaded.info().cameras, 0);
    assert_eq!(c.fov_y_deg, 45.0);
    let centre = Vec3::new(0.5, 0.5, 0.0);
    assert!((c.target - centre).length() < 1e-6, "target {}", c.target);
    // From the front-right and above (glTF: Y up, models face +Z).
    let to_eye = (c.eye - centre).normalize();
    assert!(to_eye.x > 0.2 && to_eye.y > 0.2 && to_eye.z > 0.6, "an elevated front-right diagonal: {to_eye}");
    // Every corner of the box lies inside the field of view, vertically and horizontally.
    let (f, u) = (forward(c), true_up(c));
    let r = f.cross(u);
    for p in [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)] {
        let d = p - c.eye;
        let depth = d.dot(f);
        for axis in [u, r] {
            let angle = (d.dot(axis).abs() / depth).atan().to_degrees();
            assert!(angle < 22.5, "corner {p} at {angle}° from the axis");
        }
    }
}

#[test]
fn cameras_are_chosen_by_index() {
    let dir = tmp_dir("cameras");
    let mut doc = one_triangle_doc(&dir);
    doc["cameras"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "type": "perspective", "name": "side", "perspective": { "yfov": 0.5, "znear": 0.1 } }));
    doc["cameras"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "type": "orthographic", "orthographic": { "xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10 } }));
    let n = doc["nodes"].as_array().unwrap().len();
    doc["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "camera": 1, "translation": [5.0, 0.0, 0.0], "rotation": Quat::from_rotation_y(90f32.to_radians()).to_array() }));
    doc["nodes"].as_array_mut().unwrap().push(json!({ "camera": 2 }));
    doc["scenes"][0]["nodes"].as_array_mut().unwrap().extend([json!(n), json!(n + 1)]);
    let path = dir.join("cams.gltf");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();

    let first = load_scene_with(&path, &LoadOptions::default()).unwrap();
    assert_eq!(first.scene.camera.eye, Vec3::new(0.3, 0.3, 3.0));
    assert_eq!(first.cameras.len(), 3);
    assert!(first.ignored.iter().any(|s| s.contains("orthographic cameras ignored")), "{:?}", first.ignored);
    let side = load_scene_with(&path, &LoadOptions { camera: Some(1), ..Default::default() }).unwrap();
    let c = &side.scene.camera;
    assert!((c.eye - Vec3::new(5.0, 0.0, 0.0)).length() < 1e-6);
    // Rotated 90° about +Y, the camera's −Z looks along −X.
    assert!((forward(c) - Vec3::NEG_X).length() < 1e-6, "forward {}", forward(c));
    assert!((c.fov_y_deg - 0.5f32.to_degrees()).abs() < 1e-4);
    assert_eq!(side.camera_source, "cameras[1] 'side' at nodes[2]");
    let err = load_scene_with(&path, &LoadOptions { camera: Some(7), ..Default::default() }).unwrap_err().to_string();
    assert!(err.contains("camera 7 out of range: the file has 3 cameras"), "{err}");
    let err = load_scene_with(&path, &LoadOptions { camera: Some(2), ..Default::default() }).unwrap_err().to_string();
    assert!(err.contains("cameras[2]: orthographic cameras are not supported"), "{err}");
}

#[test]
fn heavy_scene_reaches_the_requested_size() {
    for want in [1usize, 1_000, 50_001, 1_000_000] {
        let scene = heavy_scene(want);
        scene.validate().unwrap();
        let info = scene_info(&scene, &[]);
        let slack = (3.0 * (want as f64).sqrt()) as u64 + 16;
        assert!(info.triangles >= want as u64 && info.triangles <= want as u64 + slack, "{want}: {}", info.triangles);
        assert!(info.lights == 2);
    }
}

// ---- GPU tests (lavapipe in CI) ----

/// A small frame of `scene` with the validation layer on; fails on any validation message.
fn render(
    backend: trisample::render::BackendChoice,
    scene: Scene,
    settings: &RenderSettings,
) -> trisample::render::Frame {
    let mut r = renderer(backend, scene);
    let frame = r.render(settings).expect("render");
    assert_no_validation_messages(&r);
    frame
}

#[test]
fn cornell_from_gltf_renders_like_the_builtin() {
    // Geometry, materials and camera round-trip bit-exactly, so the frames must be identical.
    let loaded = load_scene(&scenes_dir().join("cornell.gltf")).unwrap();
    let settings = small_settings(64, 64);
    for backend in BACKENDS {
        let a = render(backend, cornell_box(), &settings);
        let b = render(backend, loaded.clone(), &settings);
        save_for_inspection(&b.image, &format!("gltf_cornell_{backend:?}"));
        assert!(a.image == b.image, "{backend:?}: cornell.gltf renders differently from the built-in box");
        assert!(
            a.hdr.iter().zip(&b.hdr).all(|(p, q)| p.map(f32::to_bits) == q.map(f32::to_bits)),
            "{backend:?}: radiance differs"
        );
    }
}

#[test]
fn checker_renders_on_both_backends() {
    let scene = load_scene(&scenes_dir().join("checker.gltf")).unwrap();
    let (w, h) = (96, 72);
    for backend in BACKENDS {
        let frame = render(backend, scene.clone(), &small_settings(w, h));
        save_for_inspection(&frame.image, &format!("gltf_checker_{backend:?}"));
        let img = &frame.image;
        let distinct: std::collections::HashSet<_> = img.pixels.iter().collect();
        assert!(distinct.len() > 300, "{backend:?}: only {} distinct colours", distinct.len());
        // The sky above the horizon is blue.
        let sky = mean_rgb(img, 0, 0, w, 6);
        assert!(sky[2] > sky[0] + 20.0 && sky[2] > 100.0, "{backend:?}: sky {sky:?}");
        // The floor below shows both checker colours.
        let lum = |p: [u8; 4]| 0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]);
        let floor: Vec<f64> =
            (h * 2 / 3..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| lum(img.pixel(x, y))).collect();
        let bright = floor.iter().filter(|&&l| l > 100.0).count() as f64 / floor.len() as f64;
        let dark = floor.iter().filter(|&&l| l < 40.0).count() as f64 / floor.len() as f64;
        assert!(bright > 0.1 && dark > 0.1, "{backend:?}: floor bright {bright:.2}, dark {dark:.2}");
        assert!(frame.hdr.iter().all(|p| p.iter().all(|c| c.is_finite())), "non-finite radiance");
    }
}

/// A unit cube (centred, half-size 0.5) as raw glTF buffer bytes: 24 positions then 36 u16
/// indices.
fn cube_bin() -> (Vec<u8>, usize, usize) {
    let mut pos: Vec<[f32; 3]> = Vec::new();
    let mut idx: Vec<u16> = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::from_array(std::array::from_fn(|k| if k == axis { sign } else { 0.0 }));
            let u = Vec3::from_array(std::array::from_fn(|k| if k == (axis + 1) % 3 { 1.0 } else { 0.0 }));
            let v = n.cross(u);
            let base = pos.len() as u16;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                pos.push(((n + u * a + v * b) * 0.5).to_array());
            }
            idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    let mut bin: Vec<u8> = bytemuck::cast_slice(&pos).to_vec();
    let pos_len = bin.len();
    bin.extend_from_slice(bytemuck::cast_slice(&idx));
    (bin, pos_len, idx.len() * 2)
}

/// One emissive red cube mesh placed by three nodes: a parent (translation), its child
/// (translation, rotation 45° about Z, scale 1.2) and a matrix node (scale 0.5, translation),
/// seen by a camera whose node sits under a translated rig.
fn write_hierarchy(dir: &Path) -> PathBuf {
    let (bin, pos_len, idx_len) = cube_bin();
    std::fs::write(dir.join("cube.bin"), &bin).unwrap();
    let q = Quat::from_rotation_z(45f32.to_radians());
    let matrix = Mat4::from_scale_rotation_translation(Vec3::splat(0.5), Quat::IDENTITY, Vec3::new(0.0, 1.3, 0.0));
    let doc = json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0, 2, 3] }],
        "nodes": [
            { "name": "parent", "mesh": 0, "translation": [-1.0, 0.0, 0.0], "children": [1] },
            { "name": "child", "mesh": 0, "translation": [2.0, 0.0, 0.0], "rotation": q.to_array(), "scale": [1.2, 1.2, 1.2] },
            { "name": "matrix", "mesh": 0, "matrix": matrix.to_cols_array() },
            { "name": "rig", "translation": [1.0, 0.0, 2.0], "children": [4] },
            { "name": "eye", "camera": 0, "translation": [-1.0, 0.0, 5.0] },
        ],
        "cameras": [{ "type": "perspective", "perspective": { "yfov": 40f32.to_radians(), "znear": 0.1 } }],
        "meshes": [{ "name": "cube", "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1, "material": 0 }] }],
        "materials": [{
            "name": "red_light",
            "pbrMetallicRoughness": { "baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0 },
            "emissiveFactor": [1.0, 0.0, 0.0],
            "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 4.0 } },
        }],
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "buffers": [{ "uri": "cube.bin", "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": pos_len },
            { "buffer": 0, "byteOffset": pos_len, "byteLength": idx_len },
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 24, "type": "VEC3", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5] },
            { "bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR" },
        ],
    });
    let path = dir.join("hierarchy.gltf");
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    path
}

#[test]
fn hierarchy_instancing_and_camera_place_objects() {
    let dir = tmp_dir("hierarchy");
    let scene = load_scene(&write_hierarchy(&dir)).unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(scene.meshes.len(), 1, "one glTF mesh used by three nodes is one trisample mesh");
    assert_eq!(scene.instances.len(), 3);
    assert!(scene.instances.iter().all(|i| i.mesh == 0));
    assert!((scene.camera.eye - Vec3::new(0.0, 0.0, 7.0)).length() < 1e-6, "eye {}", scene.camera.eye);
    assert!((forward(&scene.camera) - Vec3::NEG_Z).length() < 1e-6);
    let child = scene.instances[1].transform;
    assert!(
        (child.transform_point3(Vec3::ZERO) - Vec3::X).length() < 1e-6,
        "child centre at parent + child translation"
    );

    let (w, h) = (96, 96);
    for backend in BACKENDS {
        let frame = render(backend, scene.clone(), &small_settings(w, h));
        save_for_inspection(&frame.image, &format!("gltf_hierarchy_{backend:?}"));
        let at = |p: Vec3| {
            let (x, y) = project(&scene, w, h, p);
            frame.image.pixel(x, y)
        };
        let red = |p: Vec3, why: &str| {
            let c = at(p);
            assert!(c[0] > 150 && c[1] < 60 && c[2] < 60, "{backend:?}: {why} at {p} should be red, is {c:?}");
        };
        let black = |p: Vec3, why: &str| {
            let c = at(p);
            assert!(c[0] < 40 && c[1] < 40 && c[2] < 40, "{backend:?}: {why} at {p} should be empty, is {c:?}");
        };
        // Parent: a unit cube at x = −1 (front face z = 0.5).
        red(Vec3::new(-1.0, 0.0, 0.5), "parent centre");
        red(Vec3::new(-1.35, 0.35, 0.5), "parent near its corner");
        // Child: at −1 + 2 = 1, a diamond (45° about Z) of half-diagonal 0.6·√2 ≈ 0.85, front z = 0.6.
        red(Vec3::new(1.0, 0.0, 0.6), "child centre");
        red(Vec3::new(1.75, 0.0, 0.6), "child's rotated corner (beyond an unrotated cube)");
        black(Vec3::new(1.55, 0.55, 0.6), "outside the child's diamond (inside an unrotated cube)");
        // Matrix node: half-size 0.25 at y = 1.3.
        red(Vec3::new(0.0, 1.3, 0.25), "matrix node centre");
        black(Vec3::new(0.0, 1.3 + 0.42, 0.25), "beyond the matrix node's scaled cube");
        // Between them: nothing.
        black(Vec3::new(0.0, 0.0, 0.0), "the origin");
    }
}

// ---- KHR_lights_punctual ----

/// A diffuse floor (albedo 0.5, 6×6 at y = 0) seen straight down through a 1° field of view,
/// written by trisample, then given two punctual lights on nodes with transforms:
/// - a point light of intensity `i` (candela), colour (1, 0.5, 0.25), under a rig node
///   translated (0, 1, 0), itself translated (0, h − 1, 0) → at (0, h, 0);
/// - a directional light of `e` lux whose node is rotated so its −Z points down and tilted by θ
///   about Z, under a parent that is translated and scaled (which must not matter).
fn write_lit_floor(dir: &Path, h: f32, i: f32, e: f32, theta: f32) -> (PathBuf, serde_json::Value) {
    let floor = Mesh {
        name: "floor".into(),
        positions: [(-3.0, -3.0), (3.0, -3.0), (3.0, 3.0), (-3.0, 3.0)].map(|(x, z)| Vec3::new(x, 0.0, z)).to_vec(),
        normals: vec![Vec3::Y; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
        ..Default::default()
    };
    let scene = Scene {
        textures: Vec::new(),
        name: "lit".into(),
        meshes: vec![floor],
        instances: vec![Instance { mesh: 0, transform: Mat4::IDENTITY }],
        materials: vec![Material::diffuse("floor", Vec3::splat(0.5))],
        camera: Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 1.0 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    };
    let path = dir.join("lit.gltf");
    write_gltf_with(&scene, &path, BufferMode::Embedded).unwrap();
    let mut doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    doc["extensionsUsed"].as_array_mut().unwrap().push(json!("KHR_lights_punctual"));
    doc["extensions"] = json!({ "KHR_lights_punctual": { "lights": [
        { "type": "point", "name": "bulb", "color": [1.0, 0.5, 0.25], "intensity": i },
        { "type": "directional", "intensity": e },
    ] } });
    let down = Quat::from_rotation_z(theta) * Quat::from_rotation_x(-90f32.to_radians());
    let n = doc["nodes"].as_array().unwrap().len();
    let nodes = doc["nodes"].as_array_mut().unwrap();
    nodes.push(json!({ "name": "rig", "translation": [0.0, 1.0, 0.0], "children": [n + 1] }));
    nodes.push(json!({ "name": "bulb", "translation": [0.0, h - 1.0, 0.0],
        "extensions": { "KHR_lights_punctual": { "light": 0 } } }));
    nodes.push(
        json!({ "name": "sun rig", "translation": [5.0, 7.0, -2.0], "scale": [2.0, 2.0, 2.0], "children": [n + 3] }),
    );
    nodes.push(json!({ "name": "sun", "rotation": down.to_array(), "translation": [1.0, 1.0, 1.0],
        "extensions": { "KHR_lights_punctual": { "light": 1 } } }));
    doc["scenes"][0]["nodes"].as_array_mut().unwrap().extend([json!(n), json!(n + 2)]);
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    (path, doc)
}

#[test]
fn punctual_lights_load_from_nodes_and_render_the_predicted_radiance() {
    let dir = tmp_dir("punctual");
    let (h, i, e, theta) = (2.0f32, 3.0f32, 1.5f32, 40f32.to_radians());
    let (path, _) = write_lit_floor(&dir, h, i, e, theta);
    let loaded = load_scene_with(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(loaded.ignored.is_empty(), "{:?}", loaded.ignored);
    let lights = &loaded.scene.punctual_lights;
    assert_eq!(lights.len(), 2);
    let PunctualKind::Point { position } = lights[0].kind else { panic!("{:?}", lights[0]) };
    assert!((position - Vec3::new(0.0, h, 0.0)).length() < 1e-6, "point light at {position}");
    assert_eq!((lights[0].color, lights[0].intensity, lights[0].range), (Vec3::new(1.0, 0.5, 0.25), i, None));
    let PunctualKind::Directional { direction } = lights[1].kind else { panic!("{:?}", lights[1]) };
    let want_dir = Vec3::new(theta.sin(), -theta.cos(), 0.0);
    assert!((direction - want_dir).length() < 1e-6, "directional light along {direction}, expect {want_dir}");
    assert_eq!((lights[1].color, lights[1].intensity), (Vec3::ONE, e));
    assert!(loaded.info().features_used.iter().any(|f| f == "punctual lights"), "{}", loaded.info());
    assert_eq!(loaded.info().punctual_lights, 2);

    // Radiance: ρ/π · (I·colour/h² + E·cos θ), exact up to float rounding.
    let pi = std::f32::consts::PI;
    let want = 0.5 / pi * (Vec3::new(1.0, 0.5, 0.25) * i / (h * h) + Vec3::splat(e * theta.cos()));
    let settings = RenderSettings { width: 16, height: 16, light_samples: 4, ..RenderSettings::default() };
    for backend in BACKENDS {
        let frame = render(backend, loaded.scene.clone(), &settings);
        let px = |x: usize, y: usize| Vec3::from_slice(&frame.hdr[y * 16 + x][..3]);
        let got = 0.25 * (px(7, 7) + px(8, 7) + px(7, 8) + px(8, 8));
        for c in 0..3 {
            assert!((got[c] - want[c]).abs() <= 2e-5 * want[c], "{backend:?}: radiance {got}, predicted {want}");
        }
    }

    // Written by trisample, the lights read back (positions exactly, directions to rounding).
    let again = dir.join("again.glb");
    write_gltf(&loaded.scene, &again).unwrap();
    let back = load_scene(&again).unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(back.punctual_lights.len(), 2);
    assert_eq!(back.punctual_lights[0], lights[0]);
    let PunctualKind::Directional { direction: d2 } = back.punctual_lights[1].kind else { panic!() };
    assert!((d2 - direction).length() < 1e-6, "{d2} vs {direction}");
}

#[test]
fn punctual_light_errors_name_the_element_and_spot_cones_are_ignored() {
    let dir = tmp_dir("punctual_errors");
    let (path, doc) = write_lit_floor(&dir, 2.0, 1.0, 1.0, 0.0);
    let n = doc["nodes"].as_array().unwrap().len();
    let fails_with = |edit: &dyn Fn(&mut serde_json::Value), want: &str| {
        let mut d = doc.clone();
        edit(&mut d);
        std::fs::write(&path, serde_json::to_string(&d).unwrap()).unwrap();
        let err = format!("{:#}", load_scene(&path).unwrap_err());
        assert!(err.contains(want), "expected '{want}' in: {err}");
    };
    fails_with(
        &|d| d["nodes"][n - 3]["extensions"]["KHR_lights_punctual"]["light"] = json!(5),
        &format!("nodes[{}]: light 5 out of range for 2 lights", n - 3),
    );
    fails_with(
        &|d| d["extensions"]["KHR_lights_punctual"]["lights"][1]["intensity"] = json!(-2.0),
        "extensions.KHR_lights_punctual.lights[1].intensity -2 must be finite and non-negative",
    );
    fails_with(
        &|d| d["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = json!([1.0, -1.0, 0.0]),
        "extensions.KHR_lights_punctual.lights[0] ('bulb').color",
    );
    fails_with(
        &|d| d["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = json!(0.0),
        "lights[0] ('bulb').range 0 must be positive",
    );
    fails_with(
        &|d| d["extensions"]["KHR_lights_punctual"]["lights"][0]["type"] = json!("area"),
        "lights[0] ('bulb').type is not 'point', 'directional' or 'spot'",
    );
    // A required KHR_lights_punctual is honoured now.
    let mut d = doc.clone();
    d["extensionsRequired"] = json!(["KHR_lights_punctual"]);
    // A spot light loads as a point light; its cone is listed as ignored.
    d["extensions"]["KHR_lights_punctual"]["lights"][0]["type"] = json!("spot");
    d["extensions"]["KHR_lights_punctual"]["lights"][0]["spot"] = json!({ "outerConeAngle": 0.5 });
    std::fs::write(&path, serde_json::to_string(&d).unwrap()).unwrap();
    let loaded = load_scene_with(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(matches!(loaded.scene.punctual_lights[0].kind, PunctualKind::Point { .. }));
    let ignored = loaded.ignored.join("\n");
    assert!(ignored.contains("spot cone ignored") && ignored.contains("KHR_lights_punctual.lights[0]"), "{ignored}");
}

/// A floor of half-size 1 at y = 0 written as glTF, with TEXCOORD_0 (u along x, v along z, 0..1)
/// and a 16×16 PNG (2×2 cells of 8×8 texels, cells (0, 0) and (1, 1) coloured `colour`, the
/// others white) embedded through a bufferView of a second buffer.
fn write_textured_floor(dir: &Path, colour: [u8; 3]) -> (PathBuf, serde_json::Value) {
    let floor = Mesh {
        name: "floor".into(),
        positions: [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, z)| Vec3::new(x, 0.0, z)).to_vec(),
        normals: vec![Vec3::Y; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
        ..Default::default()
    };
    let scene = Scene {
        name: "textured".into(),
        meshes: vec![floor],
        instances: vec![Instance { mesh: 0, transform: Mat4::IDENTITY }],
        materials: vec![Material::diffuse("floor", Vec3::ONE)],
        camera: Camera { eye: Vec3::new(0.0, 2.0, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 40.0 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
        textures: Vec::new(),
    };
    let path = dir.join("textured.gltf");
    write_gltf_with(&scene, &path, BufferMode::External).unwrap();
    let mut doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let mut bin: Vec<u8> = Vec::new();
    for (u, v) in [(0.0f32, 0.0f32), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        bin.extend(u.to_le_bytes());
        bin.extend(v.to_le_bytes());
    }
    let img = image::RgbaImage::from_fn(16, 16, |x, y| {
        let [r, g, b] = if (x / 8 + y / 8) % 2 == 0 { colour } else { [255; 3] };
        image::Rgba([r, g, b, 255])
    });
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let png = png.into_inner();
    bin.extend(&png);
    std::fs::write(dir.join("extra.bin"), &bin).unwrap();
    let b = doc["buffers"].as_array().unwrap().len();
    doc["buffers"].as_array_mut().unwrap().push(json!({ "uri": "extra.bin", "byteLength": bin.len() }));
    let v = doc["bufferViews"].as_array().unwrap().len();
    doc["bufferViews"].as_array_mut().unwrap().extend([
        json!({ "buffer": b, "byteOffset": 0, "byteLength": 32 }),
        json!({ "buffer": b, "byteOffset": 32, "byteLength": png.len() }),
    ]);
    let a = doc["accessors"].as_array().unwrap().len();
    doc["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "bufferView": v, "componentType": 5126, "count": 4, "type": "VEC2" }));
    doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(a);
    doc["images"] = json!([{ "bufferView": v + 1, "mimeType": "image/png", "name": "checker" }]);
    doc["samplers"] = json!([{ "wrapS": 10497, "wrapT": 10497 }]);
    doc["textures"] = json!([{ "source": 0, "sampler": 0 }]);
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": 0 });
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    (path, doc)
}

fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn a_gltf_base_colour_texture_with_texcoord_0_loads_and_renders_the_checker() {
    let dir = tmp_dir("textured");
    let colour = [200u8, 100, 50];
    let (path, _) = write_textured_floor(&dir, colour);
    let loaded = load_scene_with(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(!loaded.ignored.iter().any(|i| i.contains("texture")), "{:?}", loaded.ignored);
    let mut scene = loaded.scene;
    assert_eq!(scene.textures.len(), 1);
    assert_eq!((scene.textures[0].width, scene.textures[0].height), (16, 16));
    assert_eq!(scene.materials[0].base_color_texture.map(|t| t.texture), Some(0));
    assert_eq!(scene.meshes[0].uvs, [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]);
    // Straight-down light of irradiance π: radiance = the linear texel colour.
    scene.punctual_lights.push(PunctualLight::directional(Vec3::NEG_Y, Vec3::ONE, std::f32::consts::PI));
    let lin = Vec3::new(srgb_to_linear(colour[0]), srgb_to_linear(colour[1]), srgb_to_linear(colour[2]));
    let (w, h) = (32u32, 32u32);
    for backend in BACKENDS {
        let mut r = renderer(backend, scene.clone());
        let settings = RenderSettings { width: w, height: h, light_samples: 1, ..RenderSettings::default() };
        let f = r.render(&settings).unwrap();
        for (x, z) in [(-0.5f32, -0.5f32), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)] {
            let (px, py) = project(&scene, w, h, Vec3::new(x, 0.0, z));
            let got = Vec3::from_slice(&f.hdr[(py * w + px) as usize][..3]);
            let want = if (x > 0.0) == (z > 0.0) { lin } else { Vec3::ONE };
            assert!(
                (got - want).abs().max_element() < 1e-2 * want.max_element(),
                "{backend:?}: ({x}, {z}): {got} vs {want}"
            );
        }
        assert_no_validation_messages(&r);
    }
}

#[test]
fn texture_errors_in_gltf_name_the_element() {
    let dir = tmp_dir("texture_errors");
    let (path, doc) = write_textured_floor(&dir, [0, 0, 0]);
    let fails = |doc: &serde_json::Value, name: &str| -> String {
        let p = dir.join(name);
        std::fs::write(&p, serde_json::to_string(doc).unwrap()).unwrap();
        format!("{:#}", load_scene(&p).unwrap_err())
    };
    let _ = path;
    let mut bad = doc.clone();
    bad["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": 5 });
    let e = fails(&bad, "index.gltf");
    assert!(
        e.contains("materials[0].pbrMetallicRoughness.baseColorTexture: texture 5 out of range for 1 textures"),
        "{e}"
    );
    let mut bad = doc.clone();
    let a = bad["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"].as_u64().unwrap() as usize;
    bad["accessors"][a]["count"] = json!(3);
    let e = fails(&bad, "count.gltf");
    assert!(e.contains("meshes[0].primitives[0].attributes.TEXCOORD_0: 3 uvs for 4 positions"), "{e}");
    let mut bad = doc.clone();
    bad["accessors"][a]["type"] = json!("VEC3");
    let e = fails(&bad, "vec3_uvs.gltf");
    assert!(
        e.contains("TEXCOORD_0") && e.contains(&format!("accessors[{a}]")) && e.contains("type VEC3 where VEC2"),
        "{e}"
    );
    // An image that does not decode is dropped with a note: the material is drawn without it.
    let mut bad = doc.clone();
    bad["images"] = json!([{ "uri": "data:image/png;base64,AAAAAAAA" }]);
    let p = dir.join("undecodable.gltf");
    std::fs::write(&p, serde_json::to_string(&bad).unwrap()).unwrap();
    let loaded = load_scene_with(&p, &LoadOptions::default()).unwrap();
    assert!(loaded.scene.materials[0].base_color_texture.is_none());
    let ignored = loaded.ignored.join("\n");
    assert!(
        ignored.contains("images[0] (textures[0].source) unusable, drawn without it: cannot decode the image"),
        "{ignored}"
    );
}

#[test]
fn normalized_integer_texture_coordinates_are_read_as_gltf_defines_them() {
    // KHR_mesh_quantization and core glTF: UNSIGNED_BYTE normalized uvs are c / 255.
    let dir = tmp_dir("normalized_uvs");
    let (_, mut doc) = write_textured_floor(&dir, [0, 0, 0]);
    let a = doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"].as_u64().unwrap() as usize;
    let view = doc["accessors"][a]["bufferView"].as_u64().unwrap() as usize;
    // Reinterpret bytes 8..16 of the uv view (the float uv (1, 0)) as four (u, v) byte pairs.
    let _ = view;
    doc["accessors"][a]["componentType"] = json!(5121);
    doc["accessors"][a]["normalized"] = json!(true);
    doc["accessors"][a]["byteOffset"] = json!(8);
    let p = dir.join("bytes.gltf");
    std::fs::write(&p, serde_json::to_string(&doc).unwrap()).unwrap();
    let scene = load_scene(&p).unwrap_or_else(|e| panic!("{e:#}"));
    // 1.0f32 is 00 00 80 3F: the pairs (0, 0), (128, 63), (0, 0), (0, 0).
    assert_eq!(scene.meshes[0].uvs, [Vec2::ZERO, Vec2::new(128.0 / 255.0, 63.0 / 255.0), Vec2::ZERO, Vec2::ZERO]);
}
