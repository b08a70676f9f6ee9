//! Every validation rule of the glTF loader against a malformed file the test writes itself:
//! each load fails (never panics) with a message that starts with the path and names the
//! element at fault. CPU only.

use glam::{Mat4, Vec3};
use serde_json::{json, Value};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use trisample::scene::*;

fn tmp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gltf_validation").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A valid one-triangle file as JSON + external buffer, to break one way per case.
/// Buffer layout: bufferViews[0] POSITION (36 bytes at 0), [1] NORMAL (36 at 36),
/// [2] indices (3 × u16 at 72); accessors 0, 1, 2 in the same order.
struct Case {
    dir: PathBuf,
    doc: Value,
    bin: Vec<u8>,
}

const POS: usize = 0;
const NRM: usize = 36;
const IDX: usize = 72;

fn triangle_scene() -> Scene {
    Scene {
        textures: Vec::new(),
        name: "tri".into(),
        meshes: vec![Mesh {
            name: "tri".into(),
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            indices: vec![[0, 1, 2]],
            material: 0,
            ..Default::default()
        }],
        instances: vec![Instance { mesh: 0, transform: Mat4::IDENTITY }],
        materials: vec![Material { emittance: Vec3::ONE, ..Material::diffuse("lamp", Vec3::splat(0.5)) }],
        camera: Camera {
            eye: Vec3::new(0.3, 0.3, 3.0),
            target: Vec3::new(0.3, 0.3, 0.0),
            up: Vec3::Y,
            fov_y_deg: 40.0,
        },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    }
}

impl Case {
    fn new(name: &str) -> Case {
        let dir = tmp_dir(name);
        let path = dir.join("tri.gltf");
        write_gltf_with(&triangle_scene(), &path, BufferMode::External).unwrap();
        let doc = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let bin = std::fs::read(dir.join("tri.bin")).unwrap();
        assert_eq!(bin.len(), 78, "layout the cases rely on");
        Case { dir, doc, bin }
    }

    fn path(&self) -> PathBuf {
        self.dir.join("case.gltf")
    }

    fn write(&self) -> PathBuf {
        std::fs::write(self.dir.join("tri.bin"), &self.bin).unwrap();
        std::fs::write(self.path(), serde_json::to_string_pretty(&self.doc).unwrap()).unwrap();
        self.path()
    }

    fn set_f32(&mut self, at: usize, v: f32) {
        self.bin[at..at + 4].copy_from_slice(&v.to_le_bytes());
    }

    /// Loads and expects an error containing every fragment.
    fn fails_with(&self, fragments: &[&str]) {
        let path = self.write();
        assert_load_fails(&path, &LoadOptions::default(), fragments);
    }
}

fn assert_load_fails(path: &Path, options: &LoadOptions, fragments: &[&str]) {
    let result = catch_unwind(AssertUnwindSafe(|| load_scene_with(path, options)));
    let err = match result {
        Err(_) => panic!("{}: the loader panicked", path.display()),
        Ok(Ok(_)) => panic!("{}: loaded, but should fail with {fragments:?}", path.display()),
        Ok(Err(e)) => e.to_string(),
    };
    eprintln!("{err}");
    assert!(err.starts_with(&path.display().to_string()), "the message names the file: {err}");
    for f in fragments {
        assert!(err.contains(f), "message lacks '{f}':\n  {err}");
    }
}

#[test]
fn the_base_case_loads() {
    let case = Case::new("base");
    let scene = load_scene(&case.write()).unwrap();
    assert_eq!(scene.meshes[0].positions, triangle_scene().meshes[0].positions);
}

#[test]
fn truncated_json() {
    let case = Case::new("truncated_json");
    let text = serde_json::to_string_pretty(&case.doc).unwrap();
    std::fs::write(case.path(), &text[..text.len() / 2]).unwrap();
    assert_load_fails(&case.path(), &LoadOptions::default(), &["invalid glTF JSON", "EOF", "line"]);
    std::fs::write(case.path(), "").unwrap();
    assert_load_fails(&case.path(), &LoadOptions::default(), &["invalid glTF JSON"]);
    std::fs::write(case.path(), r#"{"nodes": []}"#).unwrap();
    assert_load_fails(&case.path(), &LoadOptions::default(), &["invalid glTF JSON", "asset"]);
    let mut old = case.doc.clone();
    old["asset"]["version"] = json!("1.0");
    std::fs::write(case.path(), old.to_string()).unwrap();
    assert_load_fails(&case.path(), &LoadOptions::default(), &["asset.version is '1.0'"]);
}

#[test]
fn malformed_glb_containers() {
    let dir = tmp_dir("glb");
    let good = dir.join("good.glb");
    write_gltf(&triangle_scene(), &good).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    load_scene(&good).unwrap();
    let case = |name: &str, data: &[u8], fragments: &[&str]| {
        let path = dir.join(name);
        std::fs::write(&path, data).unwrap();
        assert_load_fails(&path, &LoadOptions::default(), fragments);
    };
    let mut wrong_magic = bytes.clone();
    wrong_magic[..4].copy_from_slice(b"glTX");
    case("magic.glb", &wrong_magic, &["not a binary glTF", "GLB magic"]);
    case("json_as.glb", b"{\"asset\":{\"version\":\"2.0\"}}", &["not a binary glTF"]);
    case("short.glb", b"glTF\x02\x00", &["GLB header truncated"]);
    case("truncated.glb", &bytes[..bytes.len() - 10], &["GLB header declares", "truncated"]);
    let mut tiny_length = bytes.clone();
    tiny_length[8..12].copy_from_slice(&4u32.to_le_bytes()); // shorter than the header itself
    case("tiny_length.glb", &tiny_length, &["shorter than the 12-byte header"]);
    let mut v1 = bytes.clone();
    v1[4..8].copy_from_slice(&1u32.to_le_bytes());
    case("v1.glb", &v1, &["container version 1"]);
    let mut huge_chunk = bytes.clone();
    huge_chunk[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    case("huge_chunk.glb", &huge_chunk, &["GLB chunk 0 (JSON)", "declares 4294967295 bytes"]);
    let mut bin_first = bytes.clone();
    bin_first[16..20].copy_from_slice(b"BIN\0");
    case("bin_first.glb", &bin_first, &["GLB chunk 0 is BIN but must be JSON"]);
    // A BIN chunk shorter than the buffer's byteLength.
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let bin_at = 20 + json_len;
    let mut short_bin = bytes[..bin_at + 8 + 40].to_vec();
    let total = short_bin.len() as u32;
    short_bin[8..12].copy_from_slice(&total.to_le_bytes());
    short_bin[bin_at..bin_at + 4].copy_from_slice(&40u32.to_le_bytes());
    case("short_bin.glb", &short_bin, &["buffers[0]: byteLength is 78 but the GLB BIN chunk holds only 40 bytes"]);
}

#[test]
fn index_out_of_range() {
    let mut case = Case::new("index_range");
    case.bin[IDX + 2..IDX + 4].copy_from_slice(&9u16.to_le_bytes());
    case.fails_with(&["meshes[0].primitives[0]: index 9 out of range for 3 vertices"]);
}

#[test]
fn non_finite_vertices_and_normals() {
    let mut case = Case::new("nan_vertex");
    case.set_f32(POS + 12 + 4, f32::NAN);
    case.fails_with(&["meshes[0].primitives[0].attributes.POSITION: vertex 1 is not finite"]);
    let mut case = Case::new("inf_vertex");
    case.set_f32(POS + 24, f32::INFINITY);
    case.fails_with(&["attributes.POSITION: vertex 2 is not finite"]);
    let mut case = Case::new("nan_normal");
    case.set_f32(NRM + 8, f32::NAN);
    case.fails_with(&["meshes[0].primitives[0].attributes.NORMAL: normal 0 is not finite"]);
}

#[test]
fn coordinates_beyond_1e18() {
    let mut case = Case::new("huge_coordinate");
    case.set_f32(POS + 12, 1e19);
    case.fails_with(&["meshes[0].primitives[0].attributes.POSITION: vertex 1", "beyond ±1e18"]);
    // Within range in object space, beyond it after the node's scale.
    let mut case = Case::new("huge_world");
    case.set_f32(POS + 12, 1e12);
    case.doc["nodes"][0]["scale"] = json!([1e8, 1.0, 1.0]);
    case.fails_with(&["nodes[0] ('tri')", "position 1 lands at", "world space", "±1e18"]);
}

#[test]
fn accessor_or_view_past_its_buffer() {
    let mut case = Case::new("accessor_past_view");
    case.doc["accessors"][0]["byteOffset"] = json!(24);
    case.fails_with(&[
        "meshes[0].primitives[0].attributes.POSITION (accessors[0])",
        "count 3 × stride 12 from byteOffset 24 needs 60 bytes but bufferViews[0] has 36",
    ]);
    let mut case = Case::new("view_past_buffer");
    case.doc["bufferViews"][0]["byteLength"] = json!(1000);
    case.fails_with(&[
        "(accessors[0]): bufferViews[0]: byteOffset 0 + byteLength 1000",
        "past the end of buffers[0] (78 bytes)",
    ]);
    let mut case = Case::new("stride_too_small");
    case.doc["bufferViews"][0]["byteStride"] = json!(8);
    case.fails_with(&["accessors[0]", "byteStride 8 is smaller than the 12-byte element"]);
    let mut case = Case::new("buffer_longer_than_file");
    case.doc["buffers"][0]["byteLength"] = json!(1_000_000_000_000_000u64);
    case.fails_with(&["buffers[0]: byteLength is 1000000000000000 but 'tri.bin' holds only 78 bytes"]);
}

#[test]
fn huge_declared_count_fails_before_allocating() {
    let mut case = Case::new("huge_count");
    case.doc["accessors"][0]["count"] = json!(4_000_000_000_000u64);
    let start = std::time::Instant::now();
    case.fails_with(&["attributes.POSITION (accessors[0]): count 4000000000000 × stride 12", "bufferViews[0] has 36"]);
    assert!(start.elapsed().as_secs_f64() < 1.0, "rejected without reading or allocating");
    let mut case = Case::new("huge_index_count");
    case.doc["accessors"][2]["count"] = json!(u64::MAX);
    case.fails_with(&["meshes[0].primitives[0].indices (accessors[2])", "bufferViews[2] has 6"]);
}

#[test]
fn missing_bin_file() {
    let mut case = Case::new("missing_bin");
    case.doc["buffers"][0]["uri"] = json!("gone%20away.bin");
    case.fails_with(&["buffers[0]: cannot read uri 'gone%20away.bin'", "gone away.bin"]);
    let mut case = Case::new("remote_uri");
    case.doc["buffers"][0]["uri"] = json!("https://example.invalid/tri.bin");
    case.fails_with(&["buffers[0]: uri 'https://example.invalid/tri.bin' is not supported"]);
    let mut case = Case::new("bad_base64");
    case.doc["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,AAAA$AAA");
    case.fails_with(&["buffers[0]: data URI: invalid base64 character '$'"]);
    let mut case = Case::new("no_uri");
    case.doc["buffers"][0].as_object_mut().unwrap().remove("uri");
    case.fails_with(&["buffers[0]: no uri and no GLB BIN chunk"]);
}

#[test]
fn unsupported_required_extension() {
    let mut case = Case::new("required_ext");
    case.doc["extensionsRequired"] =
        json!(["KHR_materials_ior", "KHR_draco_mesh_compression", "EXT_meshopt_compression"]);
    case.fails_with(&[
        "extensionsRequired: trisample cannot honour KHR_draco_mesh_compression (supported: KHR_materials_emissive_strength",
        "EXT_meshopt_compression",
        "KHR_draco_mesh_compression: Draco-compressed meshes are not supported",
        "npx @gltf-transform/cli copy in.glb out.glb",
    ]);
    // Required but supported, or merely used: loads.
    let mut case = Case::new("required_ok");
    case.doc["extensionsRequired"] = json!(["KHR_materials_transmission", "KHR_texture_transform"]);
    case.doc["extensionsUsed"] =
        json!(["KHR_materials_transmission", "KHR_lights_punctual", "KHR_texture_transform", "KHR_materials_sheen"]);
    let loaded = load_scene_with(&case.write(), &LoadOptions::default()).unwrap();
    assert!(!loaded.ignored.iter().any(|s| s.contains("KHR_texture_transform")), "{:?}", loaded.ignored);
    assert!(
        loaded.ignored.iter().any(|s| s == "KHR_materials_sheen ignored (the paper's material model has no such lobe)"),
        "{:?}",
        loaded.ignored
    );
    // KHR_lights_punctual is supported now: used, it is not listed as ignored.
    assert!(!loaded.ignored.iter().any(|s| s.contains("KHR_lights_punctual")), "{:?}", loaded.ignored);
}

#[test]
fn primitive_modes_other_than_triangles() {
    // Points and lines are skipped: a file with nothing else has nothing to render.
    for mode in [0, 1, 2, 3] {
        let mut case = Case::new(&format!("mode_{mode}"));
        case.doc["meshes"][0]["primitives"][0]["mode"] = json!(mode);
        case.fails_with(&[
            "scenes[0]: no node places a triangle mesh: nothing to render (",
            "primitives skipped (only triangles are drawn))",
        ]);
    }
    // Strips and fans are triangles: three vertices make one.
    for mode in [5, 6] {
        let mut case = Case::new(&format!("mode_{mode}"));
        case.doc["meshes"][0]["primitives"][0]["mode"] = json!(mode);
        let scene = load_scene(&case.write()).unwrap_or_else(|e| panic!("{e:#}"));
        assert_eq!(scene.meshes[0].indices.len(), 1, "mode {mode}");
    }
    let mut case = Case::new("mode_bogus");
    case.doc["meshes"][0]["primitives"][0]["mode"] = json!(42);
    case.fails_with(&["meshes[0].primitives[0]: mode is not a glTF primitive mode"]);
}

#[test]
fn unsupported_component_types() {
    // KHR_mesh_quantization: integer positions load (here 18 u16 of the float bytes: the count
    // check still applies to the element size).
    let mut case = Case::new("short_positions");
    case.doc["accessors"][0]["componentType"] = json!(5123);
    assert!(load_scene(&case.write()).is_ok());
    let mut case = Case::new("float_indices");
    case.doc["accessors"][2]["componentType"] = json!(5126);
    case.fails_with(&["indices (accessors[2]): componentType FLOAT is not supported here"]);
    let mut case = Case::new("bogus_component");
    case.doc["accessors"][2]["componentType"] = json!(7);
    case.fails_with(&["indices (accessors[2]): componentType is not a glTF component type"]);
    let mut case = Case::new("vec2_positions");
    case.doc["accessors"][0]["type"] = json!("VEC2");
    case.fails_with(&["attributes.POSITION (accessors[0]): type VEC2 where VEC3 is needed"]);
    let mut case = Case::new("sparse");
    case.doc["accessors"][0]["sparse"] = json!({
        "count": 1,
        "indices": { "bufferView": 2, "componentType": 5123 },
        "values": { "bufferView": 0 },
    });
    assert!(load_scene(&case.write()).is_ok(), "sparse accessors are read");
    case.doc["accessors"][0]["sparse"]["count"] = json!(5);
    case.fails_with(&["attributes.POSITION (accessors[0]): sparse.count 5 must be in [1, count 3]"]);
    case.doc["accessors"][0]["sparse"]["count"] = json!(1);
    case.doc["accessors"][0]["sparse"]["indices"]["componentType"] = json!(5126);
    case.fails_with(&["sparse.indices.componentType must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"]);
    case.doc["accessors"][0]["sparse"]["indices"]["componentType"] = json!(5123);
    case.doc["accessors"][0]["sparse"]["indices"]["byteOffset"] = json!(6);
    case.fails_with(&["sparse.indices: 1 entries from byteOffset 6 need 8 bytes but bufferViews[2] has 6"]);
}

#[test]
fn empty_geometry() {
    let mut case = Case::new("count_zero");
    case.doc["accessors"][0]["count"] = json!(0);
    case.fails_with(&["attributes.POSITION (accessors[0]): count is 0 (empty geometry)"]);
    let mut case = Case::new("no_primitives");
    case.doc["meshes"][0]["primitives"] = json!([]);
    case.fails_with(&["meshes[0] ('tri'): no primitives"]);
    let mut case = Case::new("no_position");
    case.doc["meshes"][0]["primitives"][0]["attributes"].as_object_mut().unwrap().remove("POSITION");
    case.fails_with(&["meshes[0].primitives[0]: no POSITION attribute"]);
    let mut case = Case::new("no_mesh_nodes");
    case.doc["scenes"][0]["nodes"] = json!([1]); // the camera only
    case.fails_with(&["scenes[0]: no node places a triangle mesh: nothing to render"]);
    let mut case = Case::new("not_triangles");
    case.doc["accessors"][2]["count"] = json!(2);
    case.fails_with(&["meshes[0].primitives[0]: 2 indices is not a multiple of 3"]);
    let mut case = Case::new("normal_count");
    case.doc["accessors"][1]["count"] = json!(2);
    case.fails_with(&["meshes[0].primitives[0].attributes.NORMAL: 2 normals for 3 positions"]);
}

#[test]
fn references_out_of_range() {
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "indices_ref",
            Box::new(|d| d["meshes"][0]["primitives"][0]["indices"] = json!(99)),
            "meshes[0].primitives[0].indices: accessor 99 out of range: the file has 3 accessors",
        ),
        ("view_ref", Box::new(|d| d["accessors"][0]["bufferView"] = json!(12)), "bufferViews[12] out of range"),
        ("buffer_ref", Box::new(|d| d["bufferViews"][0]["buffer"] = json!(3)), "buffers[3] out of range"),
        ("mesh_ref", Box::new(|d| d["nodes"][0]["mesh"] = json!(7)), "nodes[0].mesh: mesh 7 out of range for 1 meshes"),
        (
            "material_ref",
            Box::new(|d| d["meshes"][0]["primitives"][0]["material"] = json!(4)),
            "meshes[0].primitives[0].material: material 4 out of range for 1 materials",
        ),
        (
            "scene_node_ref",
            Box::new(|d| d["scenes"][0]["nodes"] = json!([0, 50])),
            "scenes[0].nodes[1]: node 50 out of range for 2 nodes",
        ),
        ("scene_ref", Box::new(|d| d["scene"] = json!(3)), "scene: scenes[3] out of range for 1 scenes"),
        (
            "child_ref",
            Box::new(|d| d["nodes"][0]["children"] = json!([9])),
            "nodes[0].children[0]: node 9 out of range for 2 nodes",
        ),
        (
            "camera_ref",
            Box::new(|d| d["nodes"][1]["camera"] = json!(5)),
            "nodes[1].camera: camera 5 out of range for 1 cameras",
        ),
        (
            "self_child",
            Box::new(|d| d["nodes"][0]["children"] = json!([0])),
            "nodes[0].children[0]: the node is its own child",
        ),
        (
            "two_parents",
            Box::new(|d| {
                d["nodes"].as_array_mut().unwrap().push(json!({ "children": [0] }));
                d["nodes"][1]["children"] = json!([0]);
                d["scenes"][0]["nodes"] = json!([1, 2]);
            }),
            "nodes[0] is a child of both nodes[1] and nodes[2]",
        ),
        (
            "cycle",
            Box::new(|d| {
                d["nodes"].as_array_mut().unwrap().push(json!({ "children": [3] }));
                d["nodes"].as_array_mut().unwrap().push(json!({ "children": [2] }));
            }),
            "the node hierarchy has a cycle",
        ),
        (
            "root_is_child",
            Box::new(|d| {
                d["nodes"][1]["children"] = json!([0]);
            }),
            "scenes[0].nodes[0]: nodes[0] is listed as a root but is a child of nodes[1]",
        ),
    ];
    for (name, edit, want) in cases {
        let mut case = Case::new(name);
        edit(&mut case.doc);
        case.fails_with(&[want]);
    }
}

#[test]
fn bad_transforms_materials_and_cameras() {
    let mut case = Case::new("zero_quat");
    case.doc["nodes"][0]["rotation"] = json!([0.0, 0.0, 0.0, 0.0]);
    case.fails_with(&["nodes[0].rotation [0.0, 0.0, 0.0, 0.0] is not a rotation quaternion"]);
    let mut case = Case::new("inf_matrix");
    case.doc["nodes"][0]["matrix"] = json!([1e39, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    case.fails_with(&["nodes[0].matrix is not finite"]);
    let mut case = Case::new("metallic");
    case.doc["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = json!(2.0);
    case.fails_with(&["materials[0] ('lamp'): pbrMetallicRoughness.metallicFactor 2 is not in [0, 1]"]);
    let mut case = Case::new("transmission");
    case.doc["materials"][0]["extensions"] = json!({ "KHR_materials_transmission": { "transmissionFactor": -0.5 } });
    case.fails_with(&["materials[0] ('lamp'): extensions.KHR_materials_transmission.transmissionFactor -0.5"]);
    let mut case = Case::new("ior");
    case.doc["materials"][0]["extensions"] = json!({ "KHR_materials_ior": { "ior": 0.5 } });
    case.fails_with(&["materials[0] ('lamp'): extensions.KHR_materials_ior.ior 0.5 must be at least 1"]);
    let mut case = Case::new("emission");
    case.doc["materials"][0]["emissiveFactor"] = json!([1.0, -1.0, 0.0]);
    case.fails_with(&["materials[0] ('lamp'): emissiveFactor"]);
    let mut case = Case::new("yfov");
    case.doc["cameras"][0]["perspective"]["yfov"] = json!(4.0);
    case.fails_with(&["cameras[0].perspective.yfov 4 is not in (0, π) radians"]);
    let mut case = Case::new("degenerate_camera");
    case.doc["nodes"][1]["matrix"] = json!([0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]);
    case.fails_with(&["nodes[1] ('camera') (cameras[0]): the node's world transform gives no view direction"]);
    let mut case = Case::new("background");
    case.doc["scenes"][0]["extras"] = json!({ "trisample": { "background": [1, 2] } });
    case.fails_with(&["scenes[0].extras.trisample.background: expected [r, g, b]"]);
    let case = Case::new("camera_choice");
    let path = case.write();
    assert_load_fails(
        &path,
        &LoadOptions { camera: Some(1), ..Default::default() },
        &["camera 1 out of range: the file has 1 cameras: cameras[0]"],
    );
}

/// Cuts and byte flips of valid files: whatever the damage, an error or a scene, never a panic.
#[test]
fn damaged_files_never_panic() {
    let dir = tmp_dir("damage");
    let gltf_path = dir.join("src.gltf");
    let glb_path = dir.join("src.glb");
    write_gltf_with(&triangle_scene(), &gltf_path, BufferMode::Embedded).unwrap();
    write_gltf(&triangle_scene(), &glb_path).unwrap();
    let mut tries = 0;
    for (src, ext) in [(&gltf_path, "gltf"), (&glb_path, "glb")] {
        let bytes = std::fs::read(src).unwrap();
        let target = dir.join(format!("damaged.{ext}"));
        let mut attempt = |data: &[u8], what: &str| {
            std::fs::write(&target, data).unwrap();
            let r = catch_unwind(AssertUnwindSafe(|| load_scene(&target)));
            assert!(r.is_ok(), "{ext} {what}: the loader panicked");
            tries += 1;
        };
        for cut in (0..bytes.len()).step_by(7) {
            attempt(&bytes[..cut], &format!("cut at {cut}"));
        }
        for at in (0..bytes.len()).step_by(5) {
            for v in [0u8, 0xff, b'9', b'-'] {
                let mut d = bytes.clone();
                d[at] = v;
                attempt(&d, &format!("byte {at} = {v}"));
            }
        }
    }
    assert!(tries > 1000);
}
