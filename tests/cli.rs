//! The command line as users and scripts see it: JSON fields are a contract, bad input is a
//! clear error (exit code 1, a message naming the problem), never a panic.

use std::process::{Command, Output};

#[path = "common/contract.rs"]
#[allow(dead_code)] // cli.rs checks render --json only
mod contract;

fn trisample(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trisample")).args(args).output().expect("run trisample")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_clear_error(args: &[&str], needle: &str) {
    let o = trisample(args);
    let err = stderr(&o);
    assert!(!o.status.success(), "{args:?} succeeded");
    // clap exits 2 on flags it cannot parse; trisample exits 1 on values it rejects.
    let code = if err.contains("For more information, try") { 2 } else { 1 };
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: message lacks '{needle}':\n{err}");
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
}

#[test]
fn render_json_has_the_contract_fields() {
    let dir = std::env::temp_dir().join(format!("trisample-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("x.png");
    let map = dir.join("map.png");
    let o = trisample(&[
        "render",
        "--backend",
        "bvh",
        "--width",
        "40",
        "--height",
        "24",
        "--method",
        "tri",
        "--levels",
        "3",
        "--threshold",
        "0.05",
        "--json",
        "--validate",
        "--out",
        out.to_str().unwrap(),
        "--sample-map",
        map.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is one JSON object");
    for key in [
        "device",
        "driver",
        "backend",
        "width",
        "height",
        "rays",
        "frame_ms",
        "passes",
        "method",
        "threshold",
        "ss",
        "levels",
    ] {
        assert!(v.get(key).is_some(), "missing '{key}' in {v}");
    }
    // Field by field against docs/OUTPUT.md: a single frame writes every field but --path's and
    // the budget's.
    contract::check("render --json", &contract::json_paths(&v, &[]), false);
    assert_eq!(v["backend"], "bvh");
    assert_eq!(v["method"], "tri");
    let levels = v["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 3);
    for key in ["level", "width", "height", "samples", "traced", "rays", "gpu_ms"] {
        assert!(levels[0].get(key).is_some(), "levels[0] lacks '{key}'");
    }
    assert_eq!(levels[0]["traced"], levels[0]["samples"], "level 0 is traced in full");
    let total: u64 = levels.iter().map(|l| l["rays"].as_u64().unwrap()).sum();
    assert_eq!(v["rays"].as_u64().unwrap(), total);
    assert!(v["passes"].as_array().unwrap().iter().all(|p| p["name"].is_string() && p["gpu_ms"].is_number()));
    assert!(image::open(&out).is_ok() && image::open(&map).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn impossible_values_are_clear_errors() {
    let base = ["render", "--backend", "bvh", "--out", "/tmp/trisample-never-written.png"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> { base.iter().chain(extra).copied().collect() };
    assert_clear_error(&with(&["--width", "0"]), "empty");
    assert_clear_error(&with(&["--height", "0", "--width", "5"]), "empty");
    assert_clear_error(&with(&["--threshold", "-0.1"]), "τ must be");
    assert_clear_error(&with(&["--threshold", "NaN"]), "τ must be");
    assert_clear_error(&with(&["--method", "quad", "--levels", "0"]), "--levels 0");
    assert_clear_error(&with(&["--method", "quad", "--levels", "many"]), "a number of levels, or auto");
    assert_clear_error(
        &with(&["--method", "quad", "--width", "4", "--height", "4", "--levels", "9"]),
        "stops shrinking at",
    );
    assert_clear_error(&with(&["--method", "ssaa", "--ss", "3"]), "power of two");
    assert_clear_error(
        &with(&["--width", "9000", "--height", "9000", "--method", "ssaa", "--ss", "4"]),
        "maxImageDimension2D",
    );
    assert_clear_error(&with(&["--bounces", "65"]), "at most 64");
    assert_clear_error(&with(&["--exposure", "0"]), "--exposure");
    assert_clear_error(&with(&["--device", "no-such-gpu"]), "no device name contains it");
    assert_clear_error(&with(&["--device", "7"]), "--device 7");
    assert_clear_error(&with(&["--method", "bogus"]), "invalid value");
    assert_clear_error(&with(&["--view", "traced", "--method", "ssaa"]), "needs a frame that refines");
    assert_clear_error(&with(&["--view", "traced", "--sample-map", "/tmp/m.png"]), "cannot be used with");
    assert_clear_error(
        &["render", "--view", "traced", "--method", "tri", "--out", "/tmp/trisample-never-written.exr"],
        "write a .png",
    );
}

/// `render --view traced` writes the debug view, names its pass and keeps the frame's counts.
#[test]
fn render_view_traced_writes_the_view_and_names_its_pass() {
    let dir = std::env::temp_dir().join(format!("trisample-view-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |view: &str, name: &str| -> serde_json::Value {
        let out = dir.join(name);
        let args = ["render", "--backend", "bvh", "--method", "tri", "--width", "32", "--height", "24", "--json"];
        let o = trisample(&[&args[..], &["--view", view, "--out", out.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(out.exists(), "no {name}");
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (image, view) = (run("image", "image.png"), run("traced", "traced.png"));
    let names = |j: &serde_json::Value| -> Vec<String> {
        j["passes"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap().to_string()).collect()
    };
    assert_eq!(names(&view).last().map(String::as_str), Some("view.traced"));
    assert_eq!(names(&view)[..names(&view).len() - 1], names(&image)[..]);
    assert_eq!(view["rays"], image["rays"], "the view traced rays");
    assert_ne!(std::fs::read(dir.join("image.png")).unwrap(), std::fs::read(dir.join("traced.png")).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn info_lists_the_device_and_back_end() {
    let o = trisample(&["info"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("ray query") && text.contains("back-end:"), "{text}");
    // The stage limits: lavapipe allows every pass, and the JSON gives both sides of the check.
    assert!(text.contains("compute stage: every pass fits (at most "), "{text}");
    let v: serde_json::Value = serde_json::from_slice(&trisample(&["info", "--json"]).stdout).unwrap();
    let (needs, limits) = (&v["stage_needs"], &v["stage_limits"]);
    for kind in ["storage_buffers", "storage_images", "sampled_images", "push_constant_bytes", "shared_memory_bytes"] {
        let (n, l) = (needs[kind].as_u64().unwrap(), limits[kind].as_u64().unwrap());
        assert!(n >= 1 && n <= l, "{kind}: needs {n}, device allows {l}");
    }
    let names = |k: &str| v[k].as_array().unwrap().iter().map(|n| n.as_str().unwrap().to_string()).collect::<Vec<_>>();
    assert_eq!(names("subgroup_needs"), ["basic", "ballot"], "{v}");
    assert!(names("subgroup_operations").contains(&"ballot".to_string()), "{v}");
}

/// `--backend auto` follows what the device is: the compute BVH on a CPU implementation such as
/// lavapipe (whose ray queries are software and slower on real meshes), hardware ray queries on
/// a GPU that has them, the BVH where they are missing. `info` and `render --json` agree and say
/// why; on a GPU the same test checks the other branches.
#[test]
fn auto_backend_follows_the_device_and_says_why() {
    let o = trisample(&["info", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let info: serde_json::Value = serde_json::from_slice(&o.stdout).expect("info --json is JSON");
    let chosen = info["chosen"].as_u64().unwrap() as usize;
    let dev = &info["devices"][chosen];
    let (want, why) = match (dev["device_type"].as_str().unwrap(), dev["ray_query"].as_bool().unwrap()) {
        ("CPU", _) => ("bvh", "CPU implementation: compute BVH is faster than its software ray queries"),
        (_, true) => ("rayquery", "hardware ray queries"),
        (_, false) => ("bvh", "no VK_KHR_ray_query + VK_KHR_acceleration_structure"),
    };
    assert_eq!((info["backend"].as_str(), info["backend_reason"].as_str()), (Some(want), Some(why)), "{info}");
    let text = String::from_utf8_lossy(&trisample(&["info"]).stdout).into_owned();
    assert!(text.contains(&format!("back-end: {want} ({why})")), "{text}");

    let out = std::env::temp_dir().join(format!("trisample-auto-{}.png", std::process::id()));
    let render = |extra: &[&str]| {
        let mut args = vec!["render", "--width", "16", "--height", "16", "--json", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = trisample(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let v = render(&[]);
    assert_eq!((v["backend"].as_str(), v["backend_reason"].as_str()), (Some(want), Some(why)), "{v}");
    let v = render(&["--backend", "bvh"]);
    assert_eq!((v["backend"].as_str(), v["backend_reason"].as_str()), (Some("bvh"), Some("requested")), "{v}");
    std::fs::remove_file(&out).ok();
}

#[test]
fn exr_output_holds_the_linear_radiance() {
    let dir = std::env::temp_dir().join(format!("trisample-exr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (png, exr) = (dir.join("x.png"), dir.join("x.exr"));
    for out in [&png, &exr] {
        let o = trisample(&[
            "render",
            "--backend",
            "bvh",
            "--width",
            "24",
            "--height",
            "24",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let hdr = image::open(&exr).expect("a readable EXR").to_rgba32f();
    let ldr = image::open(&png).unwrap().to_rgba8();
    assert_eq!(hdr.dimensions(), (24, 24));
    // The light is far above display white in linear radiance (17, 12, 4), the walls below 1;
    // the PNG is that radiance through the tone curve.
    let max = hdr.pixels().map(|p| p.0[0]).fold(0.0f32, f32::max);
    assert!(max > 10.0, "brightest linear red {max}");
    for (h, l) in hdr.pixels().zip(ldr.pixels()) {
        let expect = (trisample::tonemap::display(h.0[0], 1.0) * 255.0).round();
        assert!((expect - f32::from(l.0[0])).abs() <= 1.0, "{} vs {}", expect, l.0[0]);
    }
    let o = trisample(&["render", "--width", "8", "--height", "8", "--out", dir.join("x.jpg").to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("only .png"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `perf backends --scene FILE` measures that file (rows named after it, its triangle count) and
/// only `backends` takes a scene.
#[test]
fn perf_backends_measures_a_given_scene() {
    let dir = std::env::temp_dir().join(format!("trisample-perf-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mesh.glb");
    let f = file.to_str().unwrap();
    assert!(trisample(&["generate", "heavy", "--triangles", "3000", "--out", f]).status.success());
    let args = ["--scene", f, "--width", "16", "--height", "16", "--frames", "1", "--warmup", "0", "--json"];
    let o = trisample(&[&["perf", "backends"][..], &args[..]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).expect("an array of rows");
    assert_eq!(rows.len(), 2, "{rows:?}");
    for row in &rows {
        assert_eq!(row["what"], "mesh.glb classic", "{row}");
        assert!(row["triangles"].as_u64().unwrap() >= 3000, "not the Cornell box: {row}");
    }
    let o = trisample(&[&["perf", "scaling"][..], &args[..]].concat());
    assert!(!o.status.success() && stderr(&o).contains("only `perf backends` takes a scene"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `perf backends --json`: a row per back-end with the reason `auto` would give nothing to (both
/// are requested), and on the compute BVH its SAH cost, traversal counts per ray and the parts of
/// its build time (each within the whole), which the ray-query back-end cannot know.
#[test]
fn perf_backends_reports_traversal_counts_on_the_bvh() {
    let o =
        trisample(&["perf", "backends", "--width", "16", "--height", "16", "--frames", "1", "--warmup", "0", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).expect("an array of rows");
    assert_eq!(rows.len(), 2, "{rows:?}");
    for row in &rows {
        assert_eq!(row["backend_reason"], "requested", "{row}");
        let counted = ["sah_cost", "node_visits_per_ray", "triangle_tests_per_ray"].map(|k| row[k].as_f64());
        let parts = ["tree_ms", "collapse_ms", "upload_ms"].map(|k| row[k].as_f64());
        match row["backend"].as_str() {
            Some("bvh") => {
                let [sah, visits, tests] = counted.map(|v| v.expect("a number on the BVH"));
                // Every ray fetches at least the root; the Cornell box's 32 triangles bound the rest.
                assert!(sah >= 1.0 && visits >= 1.0 && tests > 0.0 && tests <= 32.0, "{row}");
                let parts = parts.map(|v| v.expect("build parts on the BVH"));
                let whole = row["build_ms"].as_f64().expect("build_ms");
                assert!(parts.iter().all(|&p| p >= 0.0) && parts.iter().sum::<f64>() <= whole, "{row}");
            }
            Some("rayquery") => {
                assert_eq!(counted, [None, None, None], "{row}");
                assert_eq!(parts, [None, None, None], "{row}");
            }
            other => panic!("unexpected back-end {other:?}"),
        }
    }
}

/// `--levels auto` (the default) puts level 0 two pixels apart at the frame's S with at least 3
/// levels: 3 at S = 2, 4 at S = 4 (N-rooks 8), 3 at S = 1; a number given is kept; the JSON counts the levels rendered.
/// A frame too small for auto's L takes the levels it can shrink to.
#[test]
fn levels_auto_puts_level_0_two_pixels_apart() {
    let out = std::env::temp_dir().join(format!("trisample-levels-auto-{}.png", std::process::id()));
    let levels = |extra: &[&str]| {
        let base = ["render", "--backend", "bvh", "--width", "32", "--height", "24", "--method", "quad", "--json"];
        let o = trisample(&[&base[..], extra, &["--out", out.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let counted = v["levels"].as_array().unwrap();
        // Level 0 is 2 px apart: (32·S / 2^(L−1)) + 1 samples along x on the nested lattice.
        (counted.len(), counted[0]["width"].as_u64().unwrap())
    };
    assert_eq!(levels(&[]), (3, 17));
    assert_eq!(levels(&["--ss", "4", "--finest", "nrooks8"]), (4, 17));
    assert_eq!(levels(&["--ss", "4", "--finest", "nrooks8", "--levels", "3"]), (3, 33));
    assert_eq!(levels(&["--levels", "2"]), (2, 33));
    // S = 1 keeps two refined levels: level 0 4 px apart.
    assert_eq!(levels(&["--ss", "1"]), (3, 9));
    // 1×1 at S = 4: 4 → 3 → 2 samples, three levels where auto asks four.
    let tiny = ["render", "--backend", "bvh", "--width", "1", "--height", "1", "--method", "quad", "--ss", "4"];
    let o = trisample(&[&tiny[..], &["--json", "--out", out.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["levels"].as_array().unwrap().len(), 3);
    let _ = std::fs::remove_file(out);
}

/// `perf --levels` takes auto (the default, `render`'s: 3 at S = 2) or a number, and each
/// quad and tri row of `overhead` records the L it measured.
#[test]
fn perf_levels_default_to_auto_and_take_a_number() {
    let base = ["perf", "overhead", "--width", "16", "--height", "16", "--frames", "1", "--warmup", "0", "--json"];
    let adaptive_levels = |extra: &[&str]| -> Vec<u64> {
        let o = trisample(&[&base[..], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let rows: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).expect("an array of rows");
        let adaptive = rows.iter().filter(|r| r["method"] == "quad" || r["method"] == "tri");
        adaptive.map(|r| r["levels"].as_u64().expect("levels")).collect()
    };
    assert_eq!(adaptive_levels(&[]), [3; 6], "auto at S = 2");
    assert_eq!(adaptive_levels(&["--levels", "2"]), [2; 6]);
    let o = trisample(&[&base[..], &["--levels", "many"]].concat());
    assert!(!o.status.success() && stderr(&o).contains("a number of levels, or auto"), "{}", stderr(&o));
}
