//! Camera paths and motion: determinism of a whole path on both back-ends (frames in flight equal
//! frames rendered one at a time, validation clean), a still path without reuse giving the same
//! frame every frame, path files and flags through the CLI, the reprojection host twin (exact for
//! a camera translation over a plane; disocclusion behind a moving edge; its conventions against
//! the GPU's recorded hits; orbit and dolly moving edges a few pixels a frame), and
//! `render --path` / `bench --path` writing every file and field.

mod common;

use common::*;
use glam::{DVec2, DVec3, Vec3};
use std::path::{Path, PathBuf};
use std::process::Command;
use trisample::bench::csv::{columns, TemporalFrameRow, TemporalRow};
use trisample::bench::temporal::render_sequence;
use trisample::oracles::temporal::{
    pixel_centre, reproject, reproject_sample, History, HistoryTest, Pinhole, Rejection, Surfaces,
};
use trisample::render::{BackendChoice, RenderSettings};
use trisample::sampling::{Method, SamplingParams};
use trisample::scene::path::CameraPath;
use trisample::scene::{cornell_box, Camera, Scene};

fn tri(s: &RenderSettings) -> RenderSettings {
    RenderSettings {
        sampling: SamplingParams {
            method: Method::Tri,
            levels: 3.into(),
            ss: 2,
            threshold: 0.05,
            ..SamplingParams::from(&s.sampling)
        }
        .settings()
        .unwrap(),
        ..s.clone()
    }
}

/// temporal.csv's columns before the key columns it gained (its header starts with these).
const TEMPORAL_CSV_COLUMNS: [&str; 26] = [
    "method",
    "rule",
    "lattice",
    "levels",
    "ss",
    "threshold",
    "frames",
    "rays_per_frame",
    "rays_per_pixel",
    "samples_per_pixel",
    "flip_mean",
    "flip_worst",
    "flip_worst_frame",
    "psnr",
    "psnr_worst",
    "psnr_worst_frame",
    "tpsnr",
    "tpsnr_worst",
    "ray_ratio_ssaa",
    "flip_ratio_ssaa",
    "tpsnr_minus_ssaa",
    "ray_ratio_rgss",
    "flip_ratio_rgss",
    "tpsnr_minus_rgss",
    "gpu_ms",
    "temporal",
];

/// temporal_frames.csv's columns before the key columns it gained.
const FRAME_CSV_COLUMNS: [&str; 16] = [
    "method",
    "rule",
    "lattice",
    "levels",
    "ss",
    "threshold",
    "frame",
    "rays",
    "rays_per_pixel",
    "samples_per_pixel",
    "flip_mean",
    "psnr",
    "flip_over_0_1",
    "tpsnr",
    "gpu_ms",
    "temporal",
];

/// The key columns both files gained, appended last.
const KEY_TAIL_COLUMNS: [&str; 6] = ["scale", "upscaler", "selective_samples", "finest", "metric", "coverage"];

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trisample-motion-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn trisample(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trisample")).args(args).output().unwrap()
}

/// The same path rendered twice with frames in flight, once a frame at a time, and once on a
/// fresh renderer: identical images and ray counts, on both back-ends, with no validation
/// message; the path really moves the picture.
#[test]
fn a_path_is_deterministic_on_both_backends() {
    let s = tri(&small_settings(32, 32));
    let scene = cornell_box();
    let poses = CameraPath::parse("orbit", &scene.camera).unwrap().poses(4).unwrap();
    for backend in BACKENDS {
        let mut r = renderer(backend, scene.clone());
        let a = render_sequence(&mut r, &s, &poses).unwrap();
        let b = render_sequence(&mut r, &s, &poses).unwrap();
        let mut one_by_one = Vec::new();
        for pose in &poses {
            r.set_camera(pose.clone());
            one_by_one.push(r.render(&s).unwrap());
        }
        assert_no_validation_messages(&r);
        let mut fresh = renderer(backend, scene.clone());
        let c = render_sequence(&mut fresh, &s, &poses).unwrap();
        assert_no_validation_messages(&fresh);
        for (k, alone) in one_by_one.iter().enumerate() {
            assert_eq!(a.images[k], b.images[k], "{backend:?}: frame {k} differs between two runs");
            assert_eq!(a.images[k], alone.image, "{backend:?}: frame {k} in flight vs alone");
            assert_eq!(a.images[k], c.images[k], "{backend:?}: frame {k} on a fresh renderer");
            assert_eq!(a.stats[k].rays, b.stats[k].rays, "{backend:?}: rays of frame {k}");
            assert_eq!(a.stats[k].rays, alone.stats.rays, "{backend:?}: rays of frame {k}");
        }
        assert_ne!(a.images[0], a.images[3], "{backend:?}: the orbit does not move the picture");
    }
}

/// Without reuse (the only mode the renderer has today; `--temporal` off once it exists) a still
/// camera gives the same frame every frame.
#[test]
fn a_still_path_without_reuse_repeats_the_frame() {
    let base = small_settings(32, 32);
    let scene = cornell_box();
    let poses = CameraPath::parse("still", &scene.camera).unwrap().poses(4).unwrap();
    let mut r = renderer(BackendChoice::Bvh, scene);
    for s in [base.clone(), tri(&base)] {
        let seq = render_sequence(&mut r, &s, &poses).unwrap();
        for k in 1..poses.len() {
            assert_eq!(seq.images[k], seq.images[0], "{:?}: frame {k} differs", s.sampling.method());
            assert_eq!(seq.stats[k].rays, seq.stats[0].rays);
        }
    }
    assert_no_validation_messages(&r);
}

#[test]
fn path_files_and_flags_through_the_cli() {
    let d = temp_dir("cli-errors");
    let out = d.join("x.png");
    let out = out.to_str().unwrap();
    let file = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let fails = |args: &[&str], want: &[&str]| {
        let o = trisample(args);
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!o.status.success(), "{args:?} should fail");
        for w in want {
            assert!(err.contains(w), "{args:?}: '{w}' not in: {err}");
        }
    };
    let nan = file("nan.txt", "# eye target\n0 0.3 0.3 -0.8 0.3 0.3 0\n1 nan 0.3 -0.8 0.3 0.3 0\n");
    fails(
        &["render", "--width", "8", "--height", "8", "--path", &nan, "--out", out],
        &["nan.txt", "line 3", "not finite"],
    );
    let same = file("same.txt", "0 1 1 1 1 1 1\n");
    fails(
        &["render", "--width", "8", "--height", "8", "--path", &same, "--out", out],
        &["line 1", "eye equals target"],
    );
    let order = file("order.txt", "0 0 0 5 0 0 0\n0 0 0 4 0 0 0\n");
    fails(&["render", "--path", &order, "--out", out], &["line 2", "does not increase"]);
    let empty = file("empty.txt", "# no keys\n");
    fails(&["bench", "--path", &empty, "--out-dir", d.to_str().unwrap()], &["no keys"]);
    fails(&["render", "--path", "/no/such/file", "--out", out], &["not still, orbit or dolly"]);
    fails(&["render", "--path", "orbit", "--path-frames", "0", "--out", out], &["--path-frames 0"]);
    fails(&["render", "--path-frames", "3", "--out", out], &["--path"]);
    fails(&["bench", "--gif", "--out-dir", d.to_str().unwrap()], &["--path"]);
    fails(&["bench", "--decision-churn", "--out-dir", d.to_str().unwrap()], &["--path"]);
    fails(&["view", "--path-frames", "3"], &["--path"]);
    let _ = std::fs::remove_dir_all(d);
}

/// `render --path` writes numbered frames (PNG, or EXR) and a `frames` list in its JSON.
#[test]
fn render_path_writes_a_numbered_sequence() {
    let d = temp_dir("render");
    let keys = d.join("keys.txt");
    std::fs::write(&keys, "0 0.278 0.273 -0.8 0.278 0.273 0\n1 0.30 0.28 -0.75 0.278 0.273 0 0 1 0 35\n").unwrap();
    for (spec, ext) in [("dolly", "png"), (keys.to_str().unwrap(), "exr")] {
        let out = d.join(format!("seq.{ext}"));
        let o = trisample(&[
            "render",
            "--backend",
            "bvh",
            "--validate",
            "--width",
            "16",
            "--height",
            "16",
            "--method",
            "tri",
            "--path",
            spec,
            "--path-frames",
            "3",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        // Every documented field, and with --path its own (the budget's absent).
        let mut seen = contract::json_paths(&v, &[]);
        contract::check_subset("render --json", &seen);
        seen.retain(|p| !p.starts_with("path") && !p.starts_with("frames"));
        contract::check("render --json", &seen, false);
        assert_eq!(v["path"]["frames"], 3);
        assert_eq!(v["validation_messages"], 0);
        let frames = v["frames"].as_array().unwrap();
        assert_eq!(frames.len(), 3);
        for (k, f) in frames.iter().enumerate() {
            let file = d.join(format!("seq-{k:04}.{ext}"));
            assert!(file.exists(), "{}", file.display());
            assert_eq!(f["frame"], k);
            assert_eq!(Path::new(f["out"].as_str().unwrap()), file);
            for key in ["camera", "rays", "samples_traced", "frame_ms", "gpu_ms", "passes", "levels"] {
                assert!(!f[key].is_null(), "frames[{k}].{key} missing");
            }
            assert_eq!(f["camera"]["eye"].as_array().unwrap().len(), 3);
        }
        assert_eq!(v["rays"], frames[2]["rays"], "the top level is the last frame");
        assert_ne!(frames[0]["camera"]["eye"], frames[2]["camera"]["eye"]);
    }
    let last = d.join("keys-last.png");
    let map = d.join("map.png");
    // The path file's last key: fov 35 at frame N - 1; a sample map per frame.
    #[rustfmt::skip]
    let o = trisample(&[
        "render", "--backend", "bvh", "--width", "8", "--height", "8", "--method", "quad",
        "--path", keys.to_str().unwrap(), "--path-frames", "2", "--json",
        "--sample-map", map.to_str().unwrap(), "--out", last.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["frames"][1]["camera"]["fov_y_deg"], 35.0);
    for k in 0..2 {
        assert!(d.join(format!("map-{k:04}.png")).exists() && d.join(format!("keys-last-{k:04}.png")).exists());
    }
    let _ = std::fs::remove_dir_all(d);
}

/// `bench --path orbit --path-frames 3` on 32²: temporal.json with every documented field,
/// temporal.csv and temporal_frames.csv with their columns and rows, the GIFs.
#[test]
fn bench_path_writes_every_file_and_field() {
    let d = temp_dir("bench");
    let cache = d.join("cache");
    let o = trisample(&[
        "bench",
        "--backend",
        "bvh",
        "--validate",
        "--width",
        "32",
        "--height",
        "32",
        "--reference-ss",
        "4",
        "--thresholds",
        "0.05,inf",
        "--rules",
        "support",
        "--baselines",
        "none",
        "--quiet",
        "--path",
        "orbit",
        "--path-frames",
        "3",
        "--gif",
        "--decision-churn",
        "--out-dir",
        d.to_str().unwrap(),
        "--cache-dir",
        cache.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("temporal.json")).unwrap()).unwrap();
    for key in [
        "device",
        "driver",
        "vulkan_version",
        "backend",
        "version",
        "git_revision",
        "scene",
        "settings",
        "poses",
        "reference",
        "reference_floor",
        "runs",
        "files",
    ] {
        assert!(!v[key].is_null(), "temporal.json: {key} missing");
    }
    assert!(v["reference_floor"]["flip_mean"].as_f64().is_some_and(f64::is_finite), "{}", v["reference_floor"]);
    assert_eq!(v["reference"]["floors"].as_array().map(Vec::len), v["poses"].as_array().map(Vec::len));
    assert!(v["runs"].as_array().unwrap().iter().all(|r| r["within_reference_floor"].is_boolean()));
    for key in [
        "frame",
        "path",
        "path_frames",
        "reference_ss",
        "thresholds",
        "levels",
        "rules",
        "lattice",
        "out_dir",
        "cache_dir",
        "gif",
        "decision_churn",
    ] {
        assert!(!v["settings"][key].is_null(), "settings.{key} missing");
    }
    assert_eq!(v["settings"]["path"], "orbit");
    assert_eq!(v["settings"]["thresholds"][1], "inf");
    assert_eq!(v["poses"].as_array().unwrap().len(), 3);
    assert_eq!(
        v["reference"]["cached_frames"].as_u64().unwrap() + v["reference"]["rendered_frames"].as_u64().unwrap(),
        3
    );
    let runs = v["runs"].as_array().unwrap();
    // classic, ssaa, rgss, {quad, tri} × {lattice, rgss (the default --finests at S = 2)} × 2 τ.
    assert_eq!(runs.len(), 11);
    for (i, r) in runs.iter().enumerate() {
        for key in [
            "method",
            "rule",
            "lattice",
            "levels",
            "ss",
            "threshold",
            "label",
            "frames",
            "rays_per_frame",
            "rays_per_frame_max",
            "rays_per_pixel",
            "samples_per_pixel",
            "flip_mean",
            "flip_worst",
            "flip_worst_frame",
            "psnr",
            "psnr_worst",
            "psnr_worst_frame",
            "psnr_mean_db",
            "tmse",
            "tpsnr",
            "tpsnr_worst",
            "tpsnr_worst_frame",
            "ray_ratio_ssaa",
            "flip_ratio_ssaa",
            "tpsnr_minus_ssaa",
            "ray_ratio_rgss",
            "flip_ratio_rgss",
            "tpsnr_minus_rgss",
            "gpu_ms",
            "frame_ms",
            "per_frame",
        ] {
            assert!(!r[key].is_null(), "runs[{i}].{key} missing ({})", r["label"]);
        }
        let frames = r["per_frame"].as_array().unwrap();
        assert_eq!(frames.len(), 3);
        for (k, f) in frames.iter().enumerate() {
            for key in
                ["frame", "rays", "rays_per_pixel", "samples_per_pixel", "flip_mean", "psnr", "flip_over_0_1", "gpu_ms"]
            {
                assert!(!f[key].is_null(), "runs[{i}].per_frame[{k}].{key} missing");
            }
            assert_eq!(f["tpsnr"].is_null(), k == 0, "tpsnr is null on frame 0 only");
            assert_eq!(f["tmse"].is_null(), k == 0);
        }
        // The decision's churn, on adaptive runs only: its two parts add up to the tMSE.
        let adaptive = ["quad", "tri"].contains(&r["method"].as_str().unwrap());
        let churn = &r["decision_churn"];
        assert_eq!(churn.is_null(), !adaptive, "runs[{i}].decision_churn");
        if adaptive {
            let parts = churn["tmse_changed"].as_f64().unwrap() + churn["tmse_steady"].as_f64().unwrap();
            assert!((parts - r["tmse"].as_f64().unwrap()).abs() < 1e-9 * parts.max(1.0), "runs[{i}]: {churn}");
            let share = churn["changed_share"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&share));
            // ssaa's split adds up to ssaa's tMSE.
            let ssaa = churn["ssaa_tmse_changed"].as_f64().unwrap() + churn["ssaa_tmse_steady"].as_f64().unwrap();
            assert!((ssaa - runs[1]["tmse"].as_f64().unwrap()).abs() < 1e-9 * ssaa.max(1.0), "runs[{i}]: {churn}");
            for key in ["tmse_per_changed_pixel", "tmse_per_steady_pixel"] {
                assert!(churn[key].as_f64().is_some(), "runs[{i}].decision_churn.{key}");
            }
        }
        let flip = r["flip_mean"].as_f64().unwrap();
        assert!(flip > 0.0 && flip <= r["flip_worst"].as_f64().unwrap());
    }
    assert_eq!(runs[1]["label"], "ssaa S=2");
    assert_eq!(runs[1]["ray_ratio_ssaa"], 1.0);
    assert_eq!(runs[2]["ray_ratio_rgss"], 1.0);
    let csv = std::fs::read_to_string(d.join("temporal.csv")).unwrap();
    // Field by field against docs/OUTPUT.md (with --decision-churn: its optional fields too).
    contract::check("temporal.json", &contract::json_paths(&v, &[]), true);
    contract::check_csv("temporal.csv", &csv);
    contract::check_csv("temporal_frames.csv", &std::fs::read_to_string(d.join("temporal_frames.csv")).unwrap());
    let lines: Vec<&str> = csv.lines().collect();
    let header = columns::<TemporalRow>();
    assert_eq!(lines[0], header.join(","));
    assert_eq!(header[..TEMPORAL_CSV_COLUMNS.len()], TEMPORAL_CSV_COLUMNS, "the old columns first, in their order");
    assert_eq!(header[TEMPORAL_CSV_COLUMNS.len()..], KEY_TAIL_COLUMNS, "then the key columns it gained");
    assert_eq!(lines.len(), 1 + 11);
    assert!(lines[1..].iter().all(|l| l.split(',').count() == header.len()));
    let fcsv = std::fs::read_to_string(d.join("temporal_frames.csv")).unwrap();
    let lines: Vec<&str> = fcsv.lines().collect();
    let header = columns::<TemporalFrameRow>();
    assert_eq!(lines[0], header.join(","));
    assert_eq!(header[..FRAME_CSV_COLUMNS.len()], FRAME_CSV_COLUMNS, "the old columns first, in their order");
    assert_eq!(header[FRAME_CSV_COLUMNS.len()..], KEY_TAIL_COLUMNS, "then the key columns it gained");
    assert_eq!(lines.len(), 1 + 11 * 3);
    assert!(lines[1..].iter().all(|l| l.split(',').count() == header.len()));
    let files: Vec<&str> = v["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    assert!(
        files.contains(&"gif/reference.gif")
            && files.contains(&"gif/tri-texture-cover-support-l3-t0.05-flip.gif")
            && files.contains(&"gif/quad-rgss-texture-cover-support-l3-t0.05.gif"),
        "{files:?}"
    );
    for f in files {
        assert!(d.join(f).exists(), "{f} listed but not written");
    }
    let gif = image::open(d.join("gif/ssaa-s2.gif")).unwrap();
    assert_eq!((gif.width(), gif.height()), (32, 32));
    // A second run finds every reference in the cache.
    let o = trisample(&[
        "bench",
        "--backend",
        "bvh",
        "--width",
        "32",
        "--height",
        "32",
        "--reference-ss",
        "4",
        "--thresholds",
        "0.05",
        "--rules",
        "support",
        "--quiet",
        "--path",
        "orbit",
        "--path-frames",
        "3",
        "--json",
        "--out-dir",
        d.join("again").to_str().unwrap(),
        "--cache-dir",
        cache.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let again: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(again["reference"]["cached_frames"], 3);
    // The same figures (times aside) as the first run: the path and the metrics are deterministic.
    for key in ["rays", "flip_mean", "psnr", "tpsnr"] {
        for k in 0..3 {
            assert_eq!(again["runs"][1]["per_frame"][k][key], v["runs"][1]["per_frame"][k][key], "{key} of frame {k}");
        }
    }
    let _ = std::fs::remove_dir_all(d);
}

// ---------------------------------------------------------------------------------------------
// The reprojection host twin.

/// Where a ray (unnormalised direction) meets the plane n·x = c: the distance along the
/// normalised ray, or None.
fn ray_plane(origin: DVec3, dir: DVec3, n: DVec3, c: f64) -> Option<f64> {
    let s = (c - n.dot(origin)) / n.dot(dir);
    (s > 0.0 && s.is_finite()).then(|| s * dir.length())
}

fn plane_depths(cam: &Camera, w: u32, h: u32, n: DVec3, c: f64) -> Vec<f32> {
    let p = Pinhole::new(cam, w, h);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| ray_plane(p.eye, p.direction(pixel_centre(x, y)), n, c).map_or(-1.0, |d| d as f32))
        .collect()
}

#[test]
fn reprojection_is_exact_for_a_camera_translation_over_a_plane() {
    let (w, h) = (64u32, 48u32);
    // An oblique floor y = 0 under a camera looking down at it; the camera slides by t.
    let prev = Camera { eye: Vec3::new(0.0, 3.0, 4.0), target: Vec3::new(0.0, 0.0, 0.0), up: Vec3::Y, fov_y_deg: 45.0 };
    let t = Vec3::new(0.3, 0.1, -0.2);
    let cur = Camera { eye: prev.eye + t, target: prev.target + t, ..prev.clone() };
    let floor = (DVec3::Y, 0.0);
    let depth = plane_depths(&cur, w, h, floor.0, floor.1);
    assert!(depth.iter().all(|&d| d > 0.0), "every pixel sees the floor");
    let r = reproject(&cur, &prev, w, h, &depth);
    let (pc, pp) = (Pinhole::new(&cur, w, h), Pinhole::new(&prev, w, h));
    let mut worst: f64 = 0.0;
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let got = r[i].expect("in front of the previous camera");
            // Independently: the floor point the current pixel sees, and the previous camera's
            // ray through the reprojected position must meet the floor at that same point.
            let s = (floor.1 - pc.eye.y) / pc.direction(pixel_centre(x, y)).y;
            let p = pc.eye + pc.direction(pixel_centre(x, y)) * s;
            let d = pp.direction(got.screen);
            let q = pp.eye + d * ((floor.1 - pp.eye.y) / d.y);
            worst = worst.max((q - p).length());
            assert!(((p - pp.eye).length() - got.depth).abs() < 1e-5, "depth seen from the previous eye");
        }
    }
    // The depths are f32 (as the GPU records them): 1e-6 relative at ~5 m.
    assert!(worst < 2e-5, "reprojected points miss the floor point by {worst}");

    // A fronto-parallel plane and a translation in the image plane shift every pixel by the same
    // closed-form amount: Δx = −a / (z · tan(fov/2) · aspect) · W/2, Δy = +b / (z · tan) · H/2.
    let prev = Camera { eye: Vec3::ZERO, target: Vec3::NEG_Z, up: Vec3::Y, fov_y_deg: 60.0 };
    let (a, b, z) = (0.25f64, -0.1f64, 4.0f64);
    let cur =
        Camera { eye: Vec3::new(a as f32, b as f32, 0.0), target: Vec3::new(a as f32, b as f32, -1.0), ..prev.clone() };
    let depth = plane_depths(&cur, w, h, DVec3::Z, -z);
    let r = reproject(&cur, &prev, w, h, &depth);
    let tan = (30f64).to_radians().tan();
    let aspect = f64::from(w) / f64::from(h);
    // Moving the eye right by a makes the world move left on screen: the previous position of a
    // point is to the right of where it is now.
    let shift = DVec2::new(a / (z * tan * aspect) * f64::from(w) / 2.0, -b / (z * tan) * f64::from(h) / 2.0);
    for y in 0..h {
        for x in 0..w {
            let got = r[(y * w + x) as usize].unwrap().screen;
            let want = pixel_centre(x, y) + shift;
            assert!((got - want).length() < 1e-4, "pixel ({x}, {y}): {got} vs {want}");
        }
    }

    // With the previous frame's depths the history test keeps every pixel that lands on screen,
    // at the previous pixel that holds the position.
    let prev_depth = plane_depths(&prev, w, h, DVec3::Z, -z);
    let surf = |depth: Vec<f32>| Surfaces { width: w, height: h, depth, normal: None, material: None };
    let hist =
        HistoryTest::default().history(&cur, &surf(plane_depths(&cur, w, h, DVec3::Z, -z)), &prev, &surf(prev_depth));
    let mut valid = 0;
    for y in 0..h {
        for x in 0..w {
            let want = pixel_centre(x, y) + shift;
            let on = want.x >= 0.0 && want.y >= 0.0 && want.x < f64::from(w) && want.y < f64::from(h);
            match hist[(y * w + x) as usize] {
                History::Valid { pixel, .. } => {
                    assert!(on);
                    assert_eq!(pixel, [want.x.floor() as u32, want.y.floor() as u32]);
                    valid += 1;
                }
                History::Rejected(why) => {
                    assert!(!on, "pixel ({x}, {y}) rejected ({why:?})");
                    assert_eq!(why, Rejection::OffScreen);
                }
            }
        }
    }
    assert!(valid > (w * h) as usize / 2);
}

/// A test scene for disocclusion: a back wall (material 0) at z = −10 and an occluding square
/// (material 1) at z = −5 spanning x, y ∈ [−1, 1], seen from the origin looking down −z.
fn occluder_depths(cam: &Camera, w: u32, h: u32) -> (Vec<f32>, Vec<u32>, Vec<Vec3>) {
    let p = Pinhole::new(cam, w, h);
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for y in 0..h {
        for x in 0..w {
            let d = p.direction(pixel_centre(x, y));
            let s = (-5.0 - p.eye.z) / d.z;
            let q = p.eye + d * s;
            let (depth, mat) = if q.x.abs() <= 1.0 && q.y.abs() <= 1.0 {
                (s * d.length(), 1)
            } else {
                (ray_plane(p.eye, d, DVec3::Z, -10.0).unwrap(), 0)
            };
            out.0.push(depth as f32);
            out.1.push(mat);
            out.2.push(Vec3::Z);
        }
    }
    out
}

#[test]
fn disocclusion_rejects_history_behind_a_moving_edge() {
    let (w, h) = (64u32, 64u32);
    let prev = Camera { eye: Vec3::ZERO, target: Vec3::NEG_Z, up: Vec3::Y, fov_y_deg: 40.0 };
    // The camera slides right: the occluder's edges move left faster than the wall (parallax),
    // uncovering wall on the occluder's right side.
    let slide = 0.3f32;
    let cur = Camera { eye: Vec3::new(slide, 0.0, 0.0), target: Vec3::new(slide, 0.0, -1.0), ..prev.clone() };
    let (pd, pm, pn) = occluder_depths(&prev, w, h);
    let (cd, cm, cn) = occluder_depths(&cur, w, h);
    let full = |d: Vec<f32>, m: Vec<u32>, n: Vec<Vec3>| Surfaces {
        width: w,
        height: h,
        depth: d,
        normal: Some(n),
        material: Some(m),
    };
    let bare = |d: Vec<f32>| Surfaces { width: w, height: h, depth: d, normal: None, material: None };
    let pc = Pinhole::new(&cur, w, h);
    let pp = Pinhole::new(&prev, w, h);
    // Analytically: a wall point the current pixel sees was hidden from the previous eye if the
    // segment from the previous eye to it crosses the occluder.
    let hidden_before = |x: u32, y: u32| -> Option<bool> {
        let d = pc.direction(pixel_centre(x, y));
        let s = (-5.0 - pc.eye.z) / d.z;
        let q = pc.eye + d * s;
        if q.x.abs() <= 1.0 && q.y.abs() <= 1.0 {
            return None; // the occluder itself
        }
        let p = pc.eye + d * ((-10.0 - pc.eye.z) / d.z);
        let e = pp.eye + (p - pp.eye) * 0.5; // z = −5 half way from z = 0 to z = −10
        Some(e.x.abs() <= 1.0 && e.y.abs() <= 1.0)
    };
    // Distance (pixels) of a screen position from the occluder's outline as `cam` sees it (a
    // fronto-parallel square: an axis-aligned rectangle on screen); positions within a pixel of
    // it may go either way (the history test looks at whole pixels).
    let outline = |cam: &Pinhole, s: DVec2| -> f64 {
        let lo = cam.project(DVec3::new(-1.0, 1.0, -5.0)).unwrap().screen;
        let hi = cam.project(DVec3::new(1.0, -1.0, -5.0)).unwrap().screen;
        let (dx, dy) = ((s.x - lo.x).abs().min((s.x - hi.x).abs()), (s.y - lo.y).abs().min((s.y - hi.y).abs()));
        match (s.x > lo.x && s.x < hi.x, s.y > lo.y && s.y < hi.y) {
            (true, true) => dx.min(dy),
            (true, false) => dy,
            (false, true) => dx,
            (false, false) => dx.hypot(dy),
        }
    };
    let wall_margin = |x: u32, y: u32| -> f64 {
        let d = pc.direction(pixel_centre(x, y));
        let p = pc.eye + d * ((-10.0 - pc.eye.z) / d.z);
        outline(&pp, pp.project(p).unwrap().screen)
    };
    for (name, cur_s, prev_s, reason) in [
        (
            "depth, normal, material",
            full(cd.clone(), cm.clone(), cn.clone()),
            full(pd.clone(), pm.clone(), pn.clone()),
            Rejection::Material,
        ),
        ("depth only", bare(cd.clone()), bare(pd.clone()), Rejection::Depth),
    ] {
        let hist = HistoryTest::default().history(&cur, &cur_s, &prev, &prev_s);
        let (mut disoccluded, mut rejected_behind_edge, mut occluder) = (0, 0, 0);
        for y in 0..h {
            for x in 0..w {
                let got = hist[(y * w + x) as usize];
                let Some(hidden) = hidden_before(x, y) else {
                    // The occluder moves on screen but is static geometry: its history is valid
                    // (away from its outline, where the previous pixel may hold wall).
                    if outline(&pc, pixel_centre(x, y)) >= 2.0 {
                        assert!(got.is_valid(), "{name}: occluder pixel ({x}, {y}) {got:?}");
                        occluder += 1;
                    }
                    continue;
                };
                if got == History::Rejected(Rejection::OffScreen) || wall_margin(x, y) < 1.0 {
                    continue;
                }
                if hidden {
                    disoccluded += 1;
                    assert_eq!(got, History::Rejected(reason), "{name}: disoccluded pixel ({x}, {y}) kept history");
                    rejected_behind_edge += 1;
                } else {
                    assert!(got.is_valid(), "{name}: wall pixel ({x}, {y}) visible in both frames rejected: {got:?}");
                }
            }
        }
        // The uncovered band: the occluder's edge moves by slide · f · (1/5 − 1/10) pixels
        // against the wall, f = (H/2) / tan(20°) ≈ 87.9 px: 2.6 px, over ~ the occluder's
        // height (2 / 5 · f ≈ 35 px): some 90 pixels, a pixel less at each margin.
        assert!(disoccluded >= 40, "{name}: only {disoccluded} disoccluded pixels tested");
        assert_eq!(disoccluded, rejected_behind_edge);
        assert!(occluder > 400, "{name}: {occluder} occluder pixels tested");
    }
}

/// The twin's conventions are the renderer's: the GPU's recorded first-hit distance of every
/// pixel centre equals the twin's ray (pixel centre, distance along the normalised ray) meeting
/// the floor; fed with the GPU's hits of two frames of a sliding camera, the twin keeps the
/// floor's history and rejects the floor the block uncovered.
#[test]
fn the_twin_matches_the_gpu_hits() {
    let (w, h) = (48u32, 32u32);
    let s = RenderSettings { width: w, height: h, light_samples: 1, ..RenderSettings::default() };
    for backend in BACKENDS {
        let scene = floor_and_block();
        let prev = scene.camera.clone();
        let cur = Camera {
            eye: prev.eye + Vec3::new(0.15, 0.0, 0.0),
            target: prev.target + Vec3::new(0.15, 0.0, 0.0),
            ..prev.clone()
        };
        let mut r = renderer(backend, scene);
        let mut surfaces = Vec::new();
        for cam in [&prev, &cur] {
            r.set_camera(cam.clone());
            let (_, capture) = r.render_captured(&s).unwrap();
            let level = &capture.levels[0];
            assert_eq!((level.level.width, level.level.height), (w, h), "classic's level is the screen");
            surfaces.push(Surfaces::from_hits(w, h, &level.hit));
        }
        assert_no_validation_messages(&r);
        // Depth convention on the floor pixels.
        let pc = Pinhole::new(&cur, w, h);
        let mut floor_pixels = 0;
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                if surfaces[1].material.as_ref().unwrap()[i] != 0 {
                    continue;
                }
                let want = ray_plane(pc.eye, pc.direction(pixel_centre(x, y)), DVec3::Y, 0.0).unwrap();
                let got = f64::from(surfaces[1].depth[i]);
                assert!((got - want).abs() < 1e-4 * want, "{backend:?}: pixel ({x}, {y}) depth {got} vs {want}");
                let n = surfaces[1].normal.as_ref().unwrap()[i];
                assert!((n - Vec3::Y).length() < 1e-3, "{backend:?}: floor normal {n}");
                floor_pixels += 1;
            }
        }
        assert!(floor_pixels > (w * h) as usize / 2);
        let hist = HistoryTest::default().history(&cur, &surfaces[1], &prev, &surfaces[0]);
        let count = |f: &dyn Fn(&History) -> bool| hist.iter().filter(|h| f(h)).count();
        let valid = count(&|h| h.is_valid());
        let uncovered = count(&|h| matches!(h, History::Rejected(Rejection::Material | Rejection::Depth)));
        assert!(valid > (w * h) as usize * 3 / 4, "{backend:?}: {valid} valid of {}", w * h);
        assert!(uncovered > 0, "{backend:?}: the sliding block uncovers no floor");
        // Rejections explained: a rejected floor pixel's point was hidden from the previous eye
        // by the block (analytically), or its previous position is at the block's outline
        // there; a rejected block pixel is at the block's outline now. Most hidden floor is
        // rejected (all of it but the outline's pixels).
        let pp = Pinhole::new(&prev, w, h);
        let (cur_m, prev_m) = (surfaces[1].material.as_ref().unwrap(), surfaces[0].material.as_ref().unwrap());
        let near = |m: &[u32], px: i64, py: i64, want: u32| {
            (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (x, y) = (px + dx, py + dy);
                    x >= 0
                        && y >= 0
                        && x < i64::from(w)
                        && y < i64::from(h)
                        && m[(y * i64::from(w) + x) as usize] == want
                })
            })
        };
        let (mut hidden, mut hidden_rejected) = (0, 0);
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                let rejected = matches!(hist[i], History::Rejected(Rejection::Material | Rejection::Depth));
                let prev_at = reproject_sample(&pc, &pp, pixel_centre(x, y), surfaces[1].depth[i]).unwrap().screen;
                let (px, py) = (prev_at.x.floor() as i64, prev_at.y.floor() as i64);
                if cur_m[i] == 0 {
                    let p = pc.point(pixel_centre(x, y), f64::from(surfaces[1].depth[i]));
                    // Where the segment from the previous eye to p crosses the block's plane y = 0.6.
                    let e = pp.eye + (p - pp.eye) * ((0.6 - pp.eye.y) / (p.y - pp.eye.y));
                    let was_hidden = e.x.abs() <= 0.3 && e.z.abs() <= 0.3;
                    if was_hidden {
                        hidden += 1;
                        hidden_rejected += usize::from(rejected);
                    }
                    if rejected {
                        assert!(was_hidden || near(prev_m, px, py, 1), "{backend:?}: floor pixel ({x}, {y}) rejected");
                    }
                } else if rejected {
                    assert!(near(cur_m, i64::from(x), i64::from(y), 0), "{backend:?}: block pixel ({x}, {y}) rejected");
                }
            }
        }
        assert!(hidden > 0, "{backend:?}: the sliding block uncovers no floor");
        assert!(
            hidden_rejected * 10 >= hidden * 7,
            "{backend:?}: {hidden_rejected} of {hidden} uncovered pixels rejected"
        );
    }
}

#[test]
fn reference_images_are_cached_per_pose() {
    let d = temp_dir("refs");
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let s = small_settings(16, 16);
    let bench = trisample::bench::BenchSettings {
        frame: s.clone(),
        frames: 1,
        warmup: 0,
        reference_ss: 4,
        ss: 2,
        thresholds: vec![0.05],
        levels: vec![3],
        levels_auto: false,
        rules: vec![trisample::sampling::Rule::Support],
        lattice: trisample::sampling::Lattice::Nested,
        finests: vec![trisample::sampling::Finest::Lattice],
        metrics: vec![trisample::sampling::Metric::Colour],
        coverages: vec![trisample::sampling::Coverage::Off],
        baselines: trisample::bench::Baselines::NONE,
        exposure_given: false,
        out_dir: d.clone(),
        cache_dir: d.join("cache"),
    };
    let poses = CameraPath::parse("orbit", &r.scene().camera.clone()).unwrap().poses(3).unwrap();
    let (refs, cached) = trisample::bench::temporal::references(&mut r, &bench, &poses).unwrap();
    assert_eq!(cached, 0);
    assert_ne!(refs[0], refs[2]);
    let (again, cached) = trisample::bench::temporal::references(&mut r, &bench, &poses).unwrap();
    assert_eq!((cached, &again), (3, &refs));
    // Each pose's reference is an image and its floor's numbers.
    let files: Vec<_> = std::fs::read_dir(d.join("cache")).unwrap().map(|e| e.unwrap().path()).collect();
    for ext in ["png", "json"] {
        let n = files.iter().filter(|p| p.extension().is_some_and(|e| e == ext)).count();
        assert_eq!(n, 3, "one cached reference per pose: {files:?}");
    }
    let _ = std::fs::remove_dir_all(d);
}

/// Screen motion of every pixel of frame 1 of a path at 512² (host only: first hits from the CPU
/// BVH twin, reprojected by the twin): (median, largest) over the pixels that hit.
fn path_motion(scene: &Scene, spec: &str) -> (f64, f64) {
    use trisample::accel::bvh::Traverse;
    let (w, h) = (512u32, 512u32);
    let geo = trisample::scene::WorldGeometry::from_scene(scene);
    let bvh = trisample::accel::bvh::build(&geo.triangles);
    let poses = CameraPath::parse(spec, &scene.camera).unwrap().poses(2).unwrap();
    let cur = Pinhole::new(&poses[1], w, h);
    let eye = geo.to_local(poses[1].eye);
    let depth: Vec<f32> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let d = cur.direction(pixel_centre(x, y)).as_vec3();
            bvh.intersect(&geo.triangles, eye, d, f32::INFINITY).map_or(-1.0, |hit| hit.t * d.length())
        })
        .collect();
    let r = reproject(&poses[1], &poses[0], w, h, &depth);
    let mut motion: Vec<f64> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| depth[(y * w + x) as usize] >= 0.0)
        .map(|(x, y)| (r[(y * w + x) as usize].unwrap().screen - pixel_centre(x, y)).length())
        .collect();
    motion.sort_by(f64::total_cmp);
    let (median, max) = (motion[motion.len() / 2], motion[motion.len() - 1]);
    eprintln!("{spec}: median {median:.2} px, max {max:.2} px a frame at 512²");
    (median, max)
}

/// The documented extents: at 512² orbit and dolly move the Cornell box a few pixels a frame
/// (orbit: its back wall ~2.6 px; dolly: up to ~2.5 px at the front edges), never tens.
#[test]
fn orbit_and_dolly_move_edges_a_few_pixels_a_frame() {
    let scene = cornell_box();
    let (median, max) = path_motion(&scene, "orbit");
    assert!((1.0..4.0).contains(&median) && max < 4.0, "orbit: median {median:.2} px, max {max:.2} px");
    let (median, max) = path_motion(&scene, "dolly");
    assert!((0.5..3.0).contains(&median) && max < 4.0, "dolly: median {median:.2} px, max {max:.2} px");
    let (median, max) = path_motion(&scene, "still");
    assert!(median < 1e-6 && max < 1e-6, "still: {median} {max}");
}
