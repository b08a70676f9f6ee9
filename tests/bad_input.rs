//! Bad input never crashes: malformed scene files, impossible command-line values, devices that
//! do not exist, a GPU out of memory, a missing Vulkan driver or validation layer. Each is a
//! clear error from the binary — exit code 1 (2 where clap rejects the syntax of a flag, as
//! everywhere in tests/cli.rs), a message naming the problem, no panic — within a deadline, so
//! a hang fails the test instead of stalling it.
//!
//! Also here: the fuzz target's pipeline (fuzz/fuzz_targets/scene_loader.rs) run over its seed
//! corpus, and the seeds' generator (`TRISAMPLE_WRITE_FUZZ_SEEDS=1 cargo test --test bad_input
//! fuzz_seeds` rewrites fuzz/corpus/scene_loader/seed-*). See docs/FUZZING.md.
//!
//! The GPU cases expect lavapipe (run with VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.json).

use serde_json::{json, Value};
use std::io::Read;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use trisample::accel::bvh::{self, Traverse};
use trisample::scene::*;

/// Longer than any case takes (the slowest, which open a device, take about a second on
/// lavapipe): past it the process is killed and the test fails as hung.
const DEADLINE: Duration = Duration::from_secs(30);

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs the binary with `env` added (a value of `None` removes the variable), killing it at the
/// deadline.
fn trisample_env(args: &[&str], env: &[(&str, Option<&str>)]) -> Outcome {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trisample"));
    cmd.args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    for (k, v) in env {
        match v {
            Some(v) => cmd.env(k, v),
            None => cmd.env_remove(k),
        };
    }
    let mut child = cmd.spawn().expect("run trisample");
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut s = Vec::new();
            let _ = r.read_to_end(&mut s);
            String::from_utf8_lossy(&s).into_owned()
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for trisample") {
            break status;
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            panic!("trisample {args:?} hung: killed after {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Outcome { code: status.code(), stdout: out.join().unwrap(), stderr: err.join().unwrap() }
}

fn trisample(args: &[&str]) -> Outcome {
    trisample_env(args, &[])
}

/// Expects failure with exit code `code`, every needle in stderr, and no panic.
fn assert_fails_env(args: &[&str], env: &[(&str, Option<&str>)], code: i32, needles: &[&str]) -> String {
    let o = trisample_env(args, env);
    let err = o.stderr;
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
    assert_eq!(o.code, Some(code), "{args:?}: exit code (stdout: {})\n{err}", o.stdout);
    for n in needles {
        assert!(err.contains(n), "{args:?}: message lacks '{n}':\n{err}");
    }
    err
}

fn assert_fails(args: &[&str], code: i32, needles: &[&str]) -> String {
    assert_fails_env(args, &[], code, needles)
}

fn tmp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_input").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

// ---------------------------------------------------------------------------------------------
// Scene files to break.

/// One emissive triangle and a camera (built on the Cornell box's `Scene`, so fields this test
/// does not set keep their defaults).
fn triangle_scene() -> Scene {
    use glam::{Mat4, Vec3};
    let mut scene = cornell_box();
    scene.name = "tri".into();
    scene.meshes = vec![Mesh {
        name: "tri".into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: vec![Vec3::Z; 3],
        indices: vec![[0, 1, 2]],
        material: 0,
        ..Default::default()
    }];
    scene.instances = vec![Instance { mesh: 0, transform: Mat4::IDENTITY }];
    scene.materials = vec![Material { emittance: Vec3::ONE, ..Material::diffuse("lamp", Vec3::splat(0.5)) }];
    scene.camera =
        Camera { eye: Vec3::new(0.3, 0.3, 3.0), target: Vec3::new(0.3, 0.3, 0.0), up: Vec3::Y, fov_y_deg: 40.0 };
    scene.background = Vec3::ZERO;
    scene
}

/// The one-triangle scene's JSON and its 78-byte buffer: bufferViews / accessors 0 POSITION
/// (36 bytes at 0), 1 NORMAL (36 at 36), 2 indices (3 × u16 at 72). One camera.
fn triangle_parts() -> (Value, Vec<u8>) {
    let dir = tmp_dir("parts");
    let path = dir.join("tri.gltf");
    write_gltf_with(&triangle_scene(), &path, BufferMode::External).unwrap();
    let doc: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let bin = std::fs::read(dir.join("tri.bin")).unwrap();
    assert_eq!(bin.len(), 78, "layout the cases rely on");
    assert_eq!(doc["cameras"].as_array().map(Vec::len), Some(1));
    (doc, bin)
}

const POS: usize = 0;
const IDX: usize = 72;

fn set_f32(bin: &mut [u8], at: usize, v: f32) {
    bin[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

/// Writes `doc` as `name` (.gltf) beside its buffer `tri.bin`; returns the .gltf path.
fn write_external(dir: &Path, name: &str, doc: &Value, bin: &[u8]) -> PathBuf {
    std::fs::write(dir.join("tri.bin"), bin).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_vec_pretty(doc).unwrap()).unwrap();
    path
}

fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in data.chunks(3) {
        let n =
            (u32::from(c[0]) << 16) | (u32::from(*c.get(1).unwrap_or(&0)) << 8) | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            out.push(if k <= c.len() { A[(n >> (18 - 6 * k)) as usize & 63] as char } else { '=' });
        }
    }
    out
}

/// A self-contained .gltf: the buffer as a base64 data URI.
fn embedded(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut doc = doc.clone();
    doc["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{}", base64(bin)));
    serde_json::to_vec(&doc).unwrap()
}

/// A .glb: buffers[0] refers to the BIN chunk.
fn glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut doc = doc.clone();
    doc["buffers"][0].as_object_mut().unwrap().remove("uri");
    let mut json = serde_json::to_vec(&doc).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

// ---------------------------------------------------------------------------------------------
// Malformed scene files through the command line.

/// Each case: file name, contents (or `None`: the file does not exist), what the message says.
struct FileCase {
    name: &'static str,
    bytes: Option<Vec<u8>>,
    needles: Vec<&'static str>,
}

fn malformed_files(dir: &Path) -> Vec<FileCase> {
    let (doc, bin) = triangle_parts();
    let text = serde_json::to_vec_pretty(&doc).unwrap();
    let good_glb = glb(&doc, &bin);
    let mut cases = Vec::new();
    let mut case = |name: &'static str, bytes: Option<Vec<u8>>, needles: &[&'static str]| {
        cases.push(FileCase { name, bytes, needles: needles.to_vec() })
    };

    case("truncated.gltf", Some(text[..text.len() / 2].to_vec()), &["invalid glTF JSON", "EOF"]);
    case("empty.gltf", Some(Vec::new()), &["invalid glTF JSON"]);
    case("garbage.gltf", Some(vec![0xff, 0x00, 0x13, 0x37]), &["invalid glTF JSON"]);
    let mut wrong_magic = good_glb.clone();
    wrong_magic[..4].copy_from_slice(b"glTX");
    case("magic.glb", Some(wrong_magic), &["not a binary glTF", "GLB magic"]);
    case("truncated.glb", Some(good_glb[..good_glb.len() - 10].to_vec()), &["GLB header declares", "truncated"]);

    let mut b = bin.clone();
    b[IDX + 2..IDX + 4].copy_from_slice(&9u16.to_le_bytes());
    case("index.gltf", Some(embedded(&doc, &b)), &["meshes[0].primitives[0]: index 9 out of range for 3 vertices"]);
    let mut b = bin.clone();
    set_f32(&mut b, POS + 16, f32::NAN);
    case("nan.glb", Some(glb(&doc, &b)), &["attributes.POSITION: vertex 1 is not finite (", "NaN"]);
    let mut b = bin.clone();
    set_f32(&mut b, POS + 24, f32::NEG_INFINITY);
    case("inf.gltf", Some(embedded(&doc, &b)), &["attributes.POSITION: vertex 2 is not finite", "inf"]);

    let mut d = doc.clone();
    d["accessors"][0]["byteOffset"] = json!(24);
    case(
        "accessor_past_buffer.gltf",
        Some(embedded(&d, &bin)),
        &["attributes.POSITION (accessors[0])", "needs 60 bytes but bufferViews[0] has 36"],
    );
    let mut d = doc.clone();
    d["bufferViews"][0]["byteLength"] = json!(1000);
    case("view_past_buffer.glb", Some(glb(&d, &bin)), &["bufferViews[0]", "past the end of buffers[0] (78 bytes)"]);
    let mut d = doc.clone();
    d["accessors"][0]["count"] = json!(4_000_000_000u64);
    case(
        "huge_count.gltf",
        Some(embedded(&d, &bin)),
        &["attributes.POSITION (accessors[0]): count 4000000000 × stride 12", "bufferViews[0] has 36"],
    );
    let mut d = doc.clone();
    d["accessors"][2]["count"] = json!(4_000_000_000u64);
    case("huge_index_count.glb", Some(glb(&d, &bin)), &["indices (accessors[2]): count 4000000000", "has 6"]);
    let mut d = doc.clone();
    d["buffers"][0]["byteLength"] = json!(4_000_000_000u64);
    case(
        "huge_buffer.gltf",
        Some(embedded(&d, &bin)),
        &["buffers[0]: byteLength is 4000000000 but its data URI holds only 78 bytes"],
    );

    case("missing.gltf", None, &["cannot read the file", "No such file"]);
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("no-such.bin");
    case("missing_bin.gltf", Some(serde_json::to_vec(&d).unwrap()), &["buffers[0]: cannot read uri 'no-such.bin'"]);
    std::fs::create_dir_all(dir.join("a_folder.bin")).unwrap();
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("a_folder.bin");
    case(
        "folder_bin.gltf",
        Some(serde_json::to_vec(&d).unwrap()),
        &["buffers[0]: cannot read uri 'a_folder.bin'", "not a regular file"],
    );
    // Once read to the end (never ending, or out of memory); now refused before reading.
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("/dev/zero");
    case(
        "dev_zero.gltf",
        Some(serde_json::to_vec(&d).unwrap()),
        &["buffers[0]: cannot read uri '/dev/zero'", "not a regular file"],
    );

    let mut d = doc.clone();
    d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    case(
        "required_ext.glb",
        Some(glb(&d, &bin)),
        &["extensionsRequired: trisample cannot honour KHR_draco_mesh_compression", "supported:"],
    );
    cases
}

#[test]
fn malformed_scene_files_are_clear_errors_in_render_and_scene_info() {
    let dir = tmp_dir("files");
    let (doc, bin) = triangle_parts();
    write_external(&dir, "good.gltf", &doc, &bin); // tri.bin beside the cases that name it
    let out = dir.join("never.png");
    for case in malformed_files(&dir) {
        let path = dir.join(case.name);
        if let Some(bytes) = &case.bytes {
            std::fs::write(&path, bytes).unwrap();
        }
        let mut needles = case.needles.clone();
        let shown = path.display().to_string();
        needles.push(&shown); // the message starts with the file
        assert_fails(&["scene-info", s(&path)], 1, &needles);
        // Rejected before any GPU work: with no Vulkan driver to be found, the file's error is
        // still the one reported (opening a device first would fail with "no device" instead).
        let mut no_driver: Vec<(&str, Option<&str>)> = LOADER_VARS.iter().map(|v| (*v, None)).collect();
        no_driver.push(("VK_DRIVER_FILES", Some("/nonexistent/icd.json")));
        let render = ["render", "--backend", "bvh", "--scene", s(&path), "--out", s(&out)];
        assert_fails_env(&render, &no_driver, 1, &needles);
        assert!(!out.exists(), "{}: no image written", case.name);
    }
    // The unbroken file loads, so the cases above fail for what they break.
    let good = trisample(&["scene-info", s(&dir.join("good.gltf"))]);
    assert_eq!(good.code, Some(0), "{}", good.stderr);
}

// ---------------------------------------------------------------------------------------------
// Impossible command-line values (those not already in tests/cli.rs).

#[test]
fn impossible_camera_values() {
    let dir = tmp_dir("camera");
    let (doc, bin) = triangle_parts();
    let file = write_external(&dir, "tri.gltf", &doc, &bin);
    let out = dir.join("never.png");
    let render = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> =
            ["render", "--backend", "bvh", "--out", s(&out)].iter().map(|x| x.to_string()).collect();
        v.extend(extra.iter().map(|x| x.to_string()));
        v
    };
    let fails = |extra: &[&str], code: i32, needles: &[&str]| {
        let args = render(extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_fails(&args, code, needles);
    };
    // Malformed syntax: clap's usage error (exit 2) naming the flag and the problem.
    fails(&["--look-from", "1,2"], 2, &["'--look-from <LOOK_FROM>'", "expected three comma-separated numbers"]);
    fails(&["--look-at", "1,x,3"], 2, &["'--look-at <LOOK_AT>'", "'x' in '1,x,3'"]);
    fails(&["--look-from", "1,2,inf"], 2, &["'--look-from <LOOK_FROM>'", "coordinates must be finite"]);
    fails(&["--look-from", "1,2,3,4"], 2, &["expected three comma-separated numbers"]);
    fails(&["--fov", "wide"], 2, &["'--fov <FOV>'"]);
    // Well-formed but impossible: trisample's own error (exit 1).
    fails(&["--fov", "0"], 1, &["vertical field of view 0 is not in (0, 180) degrees"]);
    fails(&["--fov", "180"], 1, &["vertical field of view 180 is not in (0, 180) degrees"]);
    fails(&["--fov=-5"], 1, &["vertical field of view -5 is not in (0, 180)"]);
    fails(&["--fov", "NaN"], 1, &["vertical field of view NaN"]);
    fails(&["--look-from", "1,1,1", "--look-at", "1,1,1"], 1, &["camera: eye equals target"]);
    fails(&["--scene", s(&file), "--camera", "5"], 1, &["camera 5 out of range: the file has 1 cameras: cameras[0]"]);
    fails(&["--camera", "0"], 1, &["--camera needs --scene"]);
    fails(&["--scene", s(&file), "--fov", "200"], 1, &["vertical field of view 200"]);
    assert_fails(&["scene-info", s(&file), "--camera", "5"], 1, &["camera 5 out of range: the file has 1 cameras"]);
    assert_fails(&["scene-info", "--camera", "1"], 1, &["--camera needs --scene"]);
    assert!(!out.exists());
}

#[test]
fn impossible_frame_values() {
    let out = std::env::temp_dir().join("trisample-bad-input-never.png");
    let o = s(&out);
    let render = |extra: &[&'static str]| -> Vec<&str> {
        let mut v = vec!["render", "--backend", "bvh", "--out", o];
        v.extend_from_slice(extra);
        v
    };
    assert_fails(&render(&["--method", "quad", "--levels", "99"]), 1, &["--levels 99", "stops shrinking at"]);
    assert_fails(&render(&["--method", "tri", "--levels", "99"]), 1, &["--levels 99", "stops shrinking at"]);
    let rotated = ["--finest rgss", "2×2 cells a pixel", "(--method quad or tri --ss 2)"];
    assert_fails(&render(&["--method", "tri", "--ss", "4", "--finest", "rgss"]), 1, &rotated);
    assert_fails(&render(&["--method", "ssaa", "--finest", "rgss"]), 1, &rotated);
    let rooks = ["--finest nrooks16 with --method quad --ss 2", "(--method quad or tri --ss 4)"];
    assert_fails(&render(&["--method", "quad", "--finest", "nrooks16"]), 1, &rooks);
    let rooks8 = ["--finest nrooks8 with --method tri --ss 8", "4×4 cells a pixel", "(--method quad or tri --ss 4)"];
    assert_fails(&render(&["--method", "tri", "--ss", "8", "--finest", "nrooks8"]), 1, &rooks8);
    let coverage = ["--coverage thin with --method ssaa", "(--method quad or tri)"];
    assert_fails(&render(&["--method", "ssaa", "--coverage", "thin"]), 1, &coverage);
    assert_fails(&render(&["--method", "tri", "--coverage", "wide"]), 2, &["'wide'", "[possible values: off, thin]"]);
    assert_fails(&render(&["--light-samples", "5000"]), 1, &["--light-samples 5000: at most 1024"]);
    assert_fails(&render(&["--light-samples", "-1"]), 2, &["unexpected argument '-1'"]);
    assert_fails(&render(&["--ss", "0"]), 1, &["--ss 0", "power of two from 1 to 16"]);
    assert_fails(&render(&["--method", "ssaa", "--ss", "32"]), 1, &["--ss 32", "power of two from 1 to 16"]);
    assert_fails(&render(&["--exposure", "inf"]), 1, &["--exposure inf: must be a finite positive number"]);
    assert_fails(&render(&["--exposure", "NaN"]), 1, &["--exposure NaN"]);
    assert_fails(
        &render(&["--width", "4294967295"]),
        1,
        &["the screen is 4294967295x512", "maxImageDimension2D (16384)"],
    );
    assert_fails(&render(&["--width", "4294967296"]), 2, &["'--width <WIDTH>'"]);
    assert_fails(
        &render(&["--width", "16385", "--height", "1", "--method", "ssaa", "--ss", "1"]),
        1,
        &["the screen is 16385x1", "maxImageDimension2D (16384)"],
    );
    let bench = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = vec!["bench", "--backend", "bvh", "--out-dir", "/nonexistent/trisample-never"];
        v.extend_from_slice(extra);
        v
    };
    assert_fails(&bench(&["--frames", "0"]), 1, &["--frames 0"]);
    assert_fails(&bench(&["--thresholds=0,-1"]), 1, &["every τ must be >= 0"]);
    assert_fails(&bench(&["--thresholds", "0,NaN"]), 1, &["every τ must be >= 0"]);
    assert_fails(&bench(&["--light-samples", "5000"]), 1, &["--light-samples 5000: at most 1024"]);
    assert!(!out.exists());
}

// ---------------------------------------------------------------------------------------------
// Devices.

#[test]
fn devices_that_do_not_exist() {
    let out = std::env::temp_dir().join("trisample-bad-input-never.png");
    for cmd in [
        vec!["info", "--device", "99"],
        vec!["render", "--device", "99", "--width", "4", "--height", "4", "--out", s(&out)],
        vec!["bench", "--device", "99", "--out-dir", "/nonexistent/trisample-never"],
    ] {
        assert_fails(&cmd, 1, &["--device 99: no such device (have 0: "]);
    }
    for cmd in [vec!["info", "--device", "voodoo2"], vec!["render", "--device", "voodoo2", "--out", s(&out)]] {
        assert_fails(&cmd, 1, &["--device 'voodoo2': no device name contains it (have 0: "]);
    }
}

/// lavapipe has ray queries, so `--backend rayquery` on a device without them cannot be run
/// through the CLI (`Renderer::new` asks for them whenever the choice is not bvh). Opening the
/// device without the extensions gives a `Gpu` that lacks them, which `resolve` must refuse.
#[test]
fn rayquery_on_a_device_without_it_is_refused() {
    use trisample::gpu::{Gpu, GpuDesc};
    use trisample::render::{BackendChoice, BackendReason};
    use trisample::shaders::Backend;
    let desc = GpuDesc { want_ray_query: false, ..Default::default() };
    let gpu = Gpu::new(&desc).expect("a Vulkan device");
    assert!(!gpu.ray_query);
    let err = BackendChoice::RayQuery.resolve(&gpu).unwrap_err();
    // The library names the setting; the command line, the flag.
    let (said, cli) = (err.to_string(), trisample::cli::describe_error(&err));
    let problem = "has no VK_KHR_ray_query + VK_KHR_acceleration_structure (the bvh back-end needs neither)";
    assert!(said.starts_with("back-end rayquery: device '") && said.contains(problem), "{said}");
    assert!(cli.starts_with("--backend rayquery: device '") && cli.contains(problem), "{cli}");
    let auto = BackendChoice::Auto.resolve(&gpu).unwrap();
    assert_eq!(auto.backend, Backend::Bvh);
    // lavapipe is a CPU device, which decides before the missing extensions do.
    let why = if gpu.info.is_cpu() { BackendReason::CpuDevice } else { BackendReason::NoRayQuery };
    assert_eq!(auto.reason, why);
    let bvh = BackendChoice::Bvh.resolve(&gpu).unwrap();
    assert_eq!((bvh.backend, bvh.reason), (Backend::Bvh, BackendReason::Requested));
}

/// VK_DRIVER_FILES as the test runs with it, else lavapipe's (for cases that hide the default
/// search paths, or that depend on lavapipe's limits).
fn driver_files() -> Option<String> {
    let lavapipe = Path::new("/usr/share/vulkan/icd.d/lvp_icd.json");
    std::env::var("VK_DRIVER_FILES").ok().or_else(|| lavapipe.exists().then(|| s(lavapipe).to_string()))
}

/// An image within maxImageDimension2D (16384², the limit) that the device cannot hold: on
/// lavapipe, whose allocations are at most 2 GiB, the 4 GiB RGBA32F screen is refused before
/// anything is allocated, naming the resource and maxMemoryAllocationSize. (A device that passes
/// that check but runs out of memory still gets a clear error: gpu-allocator's failures name the
/// resource, "allocating N bytes of GPU memory for 'name'", and a failed bind names the call.)
#[test]
fn out_of_gpu_memory_is_a_clear_error() {
    let out = std::env::temp_dir().join("trisample-bad-input-huge.png");
    let driver = driver_files();
    let args = [
        "render",
        "--backend",
        "bvh",
        "--width",
        "16384",
        "--height",
        "16384",
        "--method",
        "ssaa",
        "--ss",
        "1",
        "--out",
        s(&out),
    ];
    let start = Instant::now();
    let o = trisample_env(&args, &[("VK_DRIVER_FILES", driver.as_deref())]);
    assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
    if o.code == Some(0) {
        // A device with room for it (not lavapipe): that is fine too.
        assert!(!o.stdout.contains("llvmpipe") && !o.stderr.contains("llvmpipe"), "lavapipe held 4 GiB images?");
        let _ = std::fs::remove_file(&out);
        return;
    }
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    // The message names the resource and the failing call (or gpu-allocator's allocation).
    assert!(
        (o.stderr.contains("the screen needs 4294967296 bytes") && o.stderr.contains("maxMemoryAllocationSize"))
            || (o.stderr.contains("(16384x16384)") && o.stderr.contains("vkBindImageMemory failed"))
            || o.stderr.contains("GPU memory for '"),
        "the message names the failing call and the allocation:\n{}",
        o.stderr
    );
    assert!(start.elapsed() < Duration::from_secs(10), "failed fast: {:?}", start.elapsed());
    assert!(!out.exists());
}

// ---------------------------------------------------------------------------------------------
// The Vulkan loader: no driver, no validation layer.

/// Variables that would let the loader find drivers or layers the case means to hide.
const LOADER_VARS: [&str; 4] = ["VK_ICD_FILENAMES", "VK_ADD_DRIVER_FILES", "VK_ADD_LAYER_PATH", "VK_INSTANCE_LAYERS"];

#[test]
fn no_vulkan_driver_names_the_call() {
    let mut env: Vec<(&str, Option<&str>)> = LOADER_VARS.iter().map(|v| (*v, None)).collect();
    env.push(("VK_DRIVER_FILES", Some("/nonexistent/trisample_icd.json")));
    let out = std::env::temp_dir().join("trisample-bad-input-never.png");
    for args in [
        vec!["render", "--backend", "bvh", "--width", "8", "--height", "8", "--out", s(&out)],
        vec!["info"],
        vec!["bench", "--out-dir", "/nonexistent/trisample-never"],
    ] {
        let err = assert_fails_env(&args, &env, 1, &["error: vkCreateInstance failed: ERROR_INCOMPATIBLE_DRIVER"]);
        assert!(err.lines().filter(|l| l.starts_with("error:")).count() == 1, "one error line:\n{err}");
    }
    assert!(!out.exists());
}

#[test]
fn missing_validation_layer() {
    let driver = driver_files();
    let mut env: Vec<(&str, Option<&str>)> = LOADER_VARS.iter().map(|v| (*v, None)).collect();
    env.extend([
        ("VK_DRIVER_FILES", driver.as_deref()),
        ("VK_LAYER_PATH", Some("/nonexistent")),
        ("XDG_DATA_DIRS", Some("/nonexistent")),
        ("XDG_DATA_HOME", Some("/nonexistent")),
        ("XDG_CONFIG_DIRS", Some("/nonexistent")),
        ("VK_LOADER_LAYERS_ENABLE", Some("*validation")),
    ]);
    let dir = tmp_dir("layers");
    let out = dir.join("x.png");
    let small = ["render", "--backend", "bvh", "--width", "8", "--height", "8", "--bounces", "0", "--out", s(&out)];
    let with_validate: Vec<&str> = small.iter().copied().chain(["--validate"]).collect();
    assert_fails_env(&with_validate, &env, 1, &["--validate: VK_LAYER_KHRONOS_validation is not installed"]);
    assert_fails_env(&["info", "--validate"], &env, 1, &["--validate: VK_LAYER_KHRONOS_validation is not installed"]);
    assert!(!out.exists());
    // Without --validate, a layer asked for by the environment that cannot be found is only
    // the loader's business: the frame renders.
    let o = trisample_env(&small, &env);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(out.exists());
    env.push(("VK_LOADER_LAYERS_ENABLE", Some("VK_LAYER_trisample_does_not_exist")));
    std::fs::remove_file(&out).unwrap();
    let o = trisample_env(&small, &env);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(out.exists());
}

// ---------------------------------------------------------------------------------------------
// The fuzz target's pipeline and its seed corpus.

/// What fuzz/fuzz_targets/scene_loader.rs does with one input (keep the two alike): load as
/// .gltf or .glb, validate, describe, flatten, build the BVH, trace one ray. Returns the
/// number of world triangles, or the loader's error.
fn pipeline(bytes: &[u8], expect_glb: bool) -> Result<usize, String> {
    let base_dir = Path::new("/nonexistent/trisample-fuzz");
    let loaded = load_slice(bytes, expect_glb, base_dir, "fuzz", &LoadOptions::default()).map_err(|e| e.to_string())?;
    let scene = &loaded.scene;
    scene.validate().expect("a loaded scene passes Scene::validate");
    let _ = loaded.info().to_string();
    let _ = ShadingFeatures::of(scene);
    let geo = WorldGeometry::from_scene(scene);
    assert!(geo.triangles.iter().flatten().all(|p| p.is_finite()));
    assert!(geo.normals.iter().flatten().all(|n| n.is_finite()));
    let tree = bvh::build(&geo.triangles);
    assert!(tree.depth() <= bvh::MAX_DEPTH);
    let cam = &scene.camera;
    let dir = (cam.target - cam.eye).normalize_or_zero();
    let _ = tree.intersect(&geo.triangles, geo.to_local(cam.eye), dir, f32::MAX);
    Ok(geo.triangles.len())
}

fn pipeline_no_panic(name: &str, bytes: &[u8], expect_glb: bool) -> Result<usize, String> {
    match catch_unwind(AssertUnwindSafe(|| pipeline(bytes, expect_glb))) {
        Ok(r) => r,
        Err(_) => panic!("{name} (expect_glb {expect_glb}): the pipeline panicked"),
    }
}

/// A seed: file name, contents, whether it loads (`None`: not checked, only no panic).
fn fuzz_seeds() -> Vec<(&'static str, Vec<u8>, Option<bool>)> {
    let cornell_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.gltf");
    let cornell = std::fs::read(&cornell_path).unwrap();
    let dir = tmp_dir("seeds");
    let cornell_glb = dir.join("cornell.glb");
    write_gltf(&load_scene(&cornell_path).unwrap(), &cornell_glb).unwrap();
    let cornell_glb = std::fs::read(&cornell_glb).unwrap();

    let (doc, bin) = triangle_parts();
    // Two instances of one mesh under a TRS parent, and a second camera.
    let mut rich = doc.clone();
    let nodes = rich["nodes"].as_array_mut().unwrap();
    let mesh_node = nodes.iter().position(|n| n.get("mesh").is_some()).unwrap();
    nodes.push(json!({ "mesh": nodes[mesh_node]["mesh"].clone(), "translation": [2.0, 0.0, 0.0] }));
    nodes.push(json!({ "camera": 1, "translation": [0.0, 0.0, 5.0], "rotation": [0.0, 0.0, 0.0, 1.0] }));
    let n = nodes.len();
    nodes.push(json!({ "children": [n - 2, n - 1], "scale": [1.0, 2.0, 1.0] }));
    rich["scenes"][0]["nodes"].as_array_mut().unwrap().push(json!(n));
    rich["cameras"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "type": "perspective", "perspective": { "yfov": 0.8, "znear": 0.1 } }));

    // KHR_lights_punctual: a point light and a directional one, placed by nodes.
    let mut lit = doc.clone();
    lit["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    lit["extensions"] = json!({ "KHR_lights_punctual": { "lights": [
        { "type": "point", "color": [1.0, 0.9, 0.8], "intensity": 5.0, "range": 10.0 },
        { "type": "directional", "intensity": 2.0 },
    ] } });
    let nodes = lit["nodes"].as_array_mut().unwrap();
    let k = nodes.len();
    nodes.push(json!({ "translation": [0.0, 1.0, 1.0], "extensions": { "KHR_lights_punctual": { "light": 0 } } }));
    nodes.push(json!({ "rotation": [-0.3826834, 0.0, 0.0, 0.9238795],
        "extensions": { "KHR_lights_punctual": { "light": 1 } } }));
    lit["scenes"][0]["nodes"].as_array_mut().unwrap().extend([json!(k), json!(k + 1)]);

    let mut bad_index = bin.clone();
    bad_index[IDX + 2..IDX + 4].copy_from_slice(&9u16.to_le_bytes());
    let mut nan = bin.clone();
    set_f32(&mut nan, POS + 16, f32::NAN);
    let mut huge = doc.clone();
    huge["accessors"][0]["count"] = json!(4_000_000_000u64);
    let mut cycle = doc.clone();
    let nodes = cycle["nodes"].as_array_mut().unwrap();
    let k = nodes.len();
    nodes.push(json!({ "children": [k + 1] }));
    nodes.push(json!({ "children": [k] }));
    let mut ext = doc.clone();
    ext["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let text = embedded(&doc, &bin);
    let mut bad_magic = glb(&doc, &bin);
    bad_magic[..4].copy_from_slice(b"glTX");
    let good_glb = glb(&doc, &bin);

    vec![
        ("seed-cornell.gltf", cornell, Some(true)),
        ("seed-cornell.glb", cornell_glb, Some(true)),
        ("seed-triangle.gltf", text.clone(), Some(true)),
        ("seed-triangle.glb", good_glb.clone(), Some(true)),
        ("seed-instanced-two-cameras.gltf", embedded(&rich, &bin), Some(true)),
        // Its loading depends on the renderer supporting the extension: not checked.
        ("seed-punctual-lights.gltf", embedded(&lit, &bin), None),
        ("seed-truncated.gltf", text[..text.len() * 2 / 3].to_vec(), Some(false)),
        ("seed-truncated.glb", good_glb[..good_glb.len() - 9].to_vec(), Some(false)),
        ("seed-bad-magic.glb", bad_magic, Some(false)),
        ("seed-index-out-of-range.glb", glb(&doc, &bad_index), Some(false)),
        ("seed-nan-vertex.gltf", embedded(&doc, &nan), Some(false)),
        ("seed-huge-count.glb", glb(&huge, &bin), Some(false)),
        ("seed-node-cycle.gltf", embedded(&cycle, &bin), Some(false)),
        ("seed-required-extension.gltf", embedded(&ext, &bin), Some(false)),
    ]
}

/// The seeds in fuzz/corpus/scene_loader: what `fuzz_seeds` makes (rewritten when
/// TRISAMPLE_WRITE_FUZZ_SEEDS is set), each through the fuzz pipeline, the good ones loading.
#[test]
fn fuzz_seeds_pass_the_pipeline() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/scene_loader");
    let seeds = fuzz_seeds();
    if std::env::var_os("TRISAMPLE_WRITE_FUZZ_SEEDS").is_some() {
        std::fs::create_dir_all(&corpus).unwrap();
        for (name, bytes, _) in &seeds {
            std::fs::write(corpus.join(name), bytes).unwrap();
        }
    }
    let mut total = 0;
    for (name, _, loads) in &seeds {
        let bytes = std::fs::read(corpus.join(name))
            .unwrap_or_else(|e| panic!("{name}: {e} (TRISAMPLE_WRITE_FUZZ_SEEDS=1 writes the seeds)"));
        total += bytes.len();
        let glb = name.ends_with(".glb");
        let r = pipeline_no_panic(name, &bytes, glb);
        if let Some(loads) = loads {
            assert_eq!(r.is_ok(), *loads, "{name}: {r:?}");
        }
        // And the other way round, as the fuzz target also tries.
        let _ = pipeline_no_panic(name, &bytes, !glb);
    }
    assert!(total < 100_000, "the seeds stay small: {total} bytes");
    // Any other seed kept there must not panic either (the fuzzer's own finds, named by their
    // SHA-1 and not in git, are left out).
    for entry in std::fs::read_dir(&corpus).unwrap() {
        let path = entry.unwrap().path();
        if !path.file_name().unwrap().to_string_lossy().starts_with("seed-") {
            continue;
        }
        let bytes = std::fs::read(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let _ = pipeline_no_panic(&name, &bytes, false);
        let _ = pipeline_no_panic(&name, &bytes, true);
    }
}

/// A pipeline of `spirv` without specialisation, for the device-limit tests below.
fn pass_desc<'a>(name: &'a str, spirv: &'a [u8], push_constant_size: u32) -> trisample::gpu::ComputePipelineDesc<'a> {
    trisample::gpu::ComputePipelineDesc { name, spirv, push_constant_size, specialization: &[] }
}

/// The error a pipeline that must be refused is refused with.
fn refusal(gpu: &trisample::gpu::Gpu, desc: &trisample::gpu::ComputePipelineDesc) -> String {
    gpu.create_compute_pipeline(desc).err().expect("refused").to_string()
}

/// A shader whose workgroup exceeds the device's limits is refused at pipeline creation, naming
/// the pipeline, its size and the device's limit (the resolve shader with its LocalSize patched
/// to 4096 x 1 x 1, past every device's invocation limit that lavapipe or a GPU has).
#[test]
fn a_workgroup_beyond_the_device_limits_is_a_clear_error() {
    use trisample::gpu::{Gpu, GpuDesc};
    let mut words: Vec<u32> = bytemuck::pod_collect_to_vec(trisample::shaders::RESOLVE);
    let mut i = 5;
    let mut patched = false;
    while i < words.len() {
        let (count, op) = ((words[i] >> 16) as usize, words[i] & 0xffff);
        // OpExecutionMode (16) %main LocalSize (17) x y z
        if op == 16 && words[i + 2] == 17 {
            words[i + 3..i + 6].copy_from_slice(&[4096, 1, 1]);
            patched = true;
        }
        i += count;
    }
    assert!(patched, "the resolve shader has a literal LocalSize");
    let gpu = Gpu::new(&GpuDesc { validate: true, ..Default::default() }).unwrap();
    let spirv: &[u8] = bytemuck::cast_slice(&words);
    let err = refusal(&gpu, &pass_desc("resolve.too_wide", spirv, 0));
    assert!(err.contains("pipeline 'resolve.too_wide': workgroup 4096x1x1 (4096 invocations) exceeds device"), "{err}");
    assert_eq!(gpu.validation().count(), 0, "refused before Vulkan saw it: {:#?}", gpu.validation().messages());
}

/// A device that allows a compute stage fewer storage images than a pass binds (Vulkan
/// guarantees 4; about 60 % of Android devices allowed only that in 2021, and the trace pass
/// binds 6) gets an error naming the pipeline, the kind and both counts when the pipeline is
/// made, before Vulkan sees the layout; a pass within the limit is still made on that device.
#[test]
fn a_pass_past_the_devices_stage_limits_is_a_clear_error() {
    use trisample::gpu::{Gpu, GpuDesc};
    use trisample::shaders::Backend;
    let mut gpu = Gpu::new(&GpuDesc { validate: true, ..Default::default() }).unwrap();
    gpu.limits.stage.storage_images = 4;
    let err = refusal(&gpu, &pass_desc("level_trace.small_device", trisample::shaders::level_trace(Backend::Bvh), 80));
    assert!(err.contains("pipeline 'level_trace.small_device' needs more than device"), "{err}");
    assert!(err.contains("storage images: 6 (at most 4)"), "{err}");
    assert!(!err.contains("storage buffers"), "only the kind past its limit is named: {err}");
    let fits = pass_desc("mask.small_device", trisample::shaders::MASK, 48);
    gpu.create_compute_pipeline(&fits).expect("the mask pass binds one storage image");
    gpu.limits.stage.push_constant_bytes = 32;
    let err = refusal(&gpu, &fits);
    assert!(err.contains("push-constant bytes: 48 (at most 32)"), "{err}");
    // lavapipe's own limits are far above these, so the layer has nothing to say either way;
    // what this checks is that the refusals and the pass made left it silent.
    assert_eq!(gpu.validation().count(), 0, "{:#?}", gpu.validation().messages());
}

/// A device whose compute shaders lack subgroup ballots (Vulkan requires only the basic
/// operations) gets an error naming the pipeline and the operation when a compaction pass is
/// made; a pass without subgroup operations is still made.
#[test]
fn a_pass_using_subgroup_operations_the_device_lacks_is_a_clear_error() {
    use trisample::gpu::{Gpu, GpuDesc};
    let mut gpu = Gpu::new(&GpuDesc { validate: true, ..Default::default() }).unwrap();
    gpu.limits.subgroup_operations = ash::vk::SubgroupFeatureFlags::BASIC.as_raw();
    let err = refusal(&gpu, &pass_desc("mask.no_ballot", trisample::shaders::MASK, 48));
    assert!(err.contains("pipeline 'mask.no_ballot' uses subgroup operations device"), "{err}");
    assert!(err.ends_with("does not offer compute shaders: ballot (VkPhysicalDeviceSubgroupProperties)"), "{err}");
    let plain = pass_desc("resolve.no_ballot", trisample::shaders::RESOLVE, 72);
    gpu.create_compute_pipeline(&plain).expect("the resolve pass uses no subgroup operations");
    assert_eq!(gpu.validation().count(), 0, "{:#?}", gpu.validation().messages());
}
