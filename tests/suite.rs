//! The bench suite: its scenes render on both back-ends and read back from their
//! committed glTF files; the thin features are there in a high-rate render; `bench --suite`
//! writes every file and field; missed features on a real frame, with the GPU edge mask checked
//! against a host twin by materials.

mod common;

use common::*;
use glam::Vec3;
use std::path::PathBuf;
use std::process::Command;
use trisample::bench::csv::{columns, ResultsRow};
use trisample::render::{BackendChoice, RenderSettings, Renderer};
use trisample::sampling::{Coverage, Method, SamplingParams, SamplingSettings, Scheme};
use trisample::scene::suite::{
    highlights_scene, stripes_scene, suite_scene, thin_features, thin_scene, write_suite_gltf, SUITE_SCENES,
};
use trisample::scene::{load_scene_with, LoadOptions, Scene};

/// The key columns results.csv gained, after the columns it has always had.
const RESULTS_CSV_GAINED: &str = ",scale,upscaler,selective_samples,finest,metric,coverage,temporal";

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trisample-suite-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Same meshes (positions, normals, indices, uvs, materials), instances, materials, textures,
/// lights, camera (as the renderer sees it) and background, to `tol` (relative above 1).
fn assert_same_scene(a: &Scene, b: &Scene, tol: f32) {
    let close = |x: f32, y: f32| (x - y).abs() <= tol * x.abs().max(y.abs()).max(1.0);
    let close3 = |x: Vec3, y: Vec3| (0..3).all(|k| close(x[k], y[k]));
    assert_eq!(a.meshes.len(), b.meshes.len());
    for (m, n) in a.meshes.iter().zip(&b.meshes) {
        assert_eq!((&m.name, m.material, &m.indices), (&n.name, n.material, &n.indices));
        assert_eq!((m.positions.len(), m.normals.len()), (n.positions.len(), n.normals.len()), "{}", m.name);
        assert!(m.positions.iter().zip(&n.positions).all(|(&x, &y)| close3(x, y)), "{}: positions", m.name);
        assert!(m.normals.iter().zip(&n.normals).all(|(&x, &y)| close3(x, y)), "{}: normals", m.name);
        assert_eq!(m.uvs, n.uvs, "{}: uvs", m.name);
    }
    assert_eq!(a.instances.len(), b.instances.len());
    for (i, j) in a.instances.iter().zip(&b.instances) {
        assert_eq!(i.mesh, j.mesh);
        let (x, y) = (i.transform.to_cols_array(), j.transform.to_cols_array());
        assert!(x.iter().zip(&y).all(|(s, t)| close(*s, *t)), "transform {x:?} vs {y:?}");
    }
    assert_eq!(a.materials.len(), b.materials.len());
    for (p, q) in a.materials.iter().zip(&b.materials) {
        let ok = p.name == q.name
            && close3(p.base_color, q.base_color)
            && close3(p.emittance, q.emittance)
            && close(p.roughness, q.roughness)
            && close(p.reflectance, q.reflectance)
            && close(p.transparency, q.transparency)
            && close(p.ior, q.ior)
            && p.base_color_texture == q.base_color_texture;
        assert!(ok, "{p:?} vs {q:?}");
    }
    assert_eq!(a.textures, b.textures);
    assert_eq!(a.punctual_lights.len(), b.punctual_lights.len());
    for (p, q) in a.punctual_lights.iter().zip(&b.punctual_lights) {
        assert!(close3(p.color * p.intensity, q.color * q.intensity), "{p:?} vs {q:?}");
    }
    let forward = |c: &trisample::scene::Camera| (c.target - c.eye).normalize();
    let (c, d) = (&a.camera, &b.camera);
    assert!(close3(c.eye, d.eye), "camera eye {} vs {}", c.eye, d.eye);
    assert!(close3(forward(c), forward(d)), "camera direction");
    assert!(close(c.fov_y_deg, d.fov_y_deg), "camera fov");
    assert!(close3(a.background, b.background), "background");
}

#[test]
fn committed_suite_scenes_match_their_generators() {
    let write = std::env::var_os("TRISAMPLE_WRITE_SCENES").is_some();
    for (file, scene) in
        [("thin.gltf", thin_scene()), ("stripes.gltf", stripes_scene()), ("highlights.gltf", highlights_scene())]
    {
        let path = scenes_dir().join(file);
        if write {
            write_suite_gltf(&scene, &path).unwrap();
        }
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(size < 1 << 20, "{file}: {size} bytes, keep committed scenes under 1 MB");
        let loaded = load_scene_with(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{file}: {e:#}"));
        assert!(loaded.ignored.is_empty(), "{file}: ignored {:?}", loaded.ignored);
        // 1e-6: the spheres' sin/cos come from the libm of the machine that wrote the files.
        assert_same_scene(&loaded.scene, &scene, 1e-6);
    }
}

#[test]
fn every_suite_scene_renders_non_black_on_both_backends() {
    for name in SUITE_SCENES {
        for backend in BACKENDS {
            let mut r = renderer(backend, suite_scene(name).unwrap());
            let f = r.render(&small_settings(64, 64)).unwrap_or_else(|e| panic!("{name} {backend:?}: {e:#}"));
            assert_finite_frame(&f, name);
            let mean = mean_rgb(&f.image, 0, 0, 64, 64);
            let lit = f.image.pixels.iter().filter(|p| p[..3].iter().any(|&c| c > 40)).count();
            // Every scene is lit over much of the frame (the darkest, highlights, is a dim floor).
            assert!(
                mean.iter().sum::<f64>() > 3.0 * 15.0 && lit > 64 * 64 / 4,
                "{name} {backend:?}: mean {mean:?}, {lit} lit pixels"
            );
            save_for_inspection(&f.image, &format!("suite-{name}-{backend:?}"));
            assert_no_validation_messages(&r);
        }
    }
}

/// The pixels a feature's centre line crosses in a `size`² frame.
fn footprint(scene: &Scene, size: u32, a: Vec3, b: Vec3) -> Vec<(u32, u32)> {
    let mut px: Vec<(u32, u32)> = (0..=400).map(|k| project(scene, size, size, a.lerp(b, k as f32 / 400.0))).collect();
    px.sort_unstable();
    px.dedup();
    px
}

#[test]
fn thin_features_are_visible_in_a_high_rate_render() {
    // 128² at SSAA 16×16: samples 1/16 px apart = 0.25 px of the 512² frame the widths are given
    // for, as fine as the thinnest feature, so every one is hit. The same frame without the
    // features isolates each one's change to the image.
    let size = 128;
    let scene = thin_scene();
    let mut bare = thin_scene();
    let is_feature = |name: &str| ["wire", "slat", "rail"].iter().any(|p| name.starts_with(p));
    let keep: Vec<bool> = bare.meshes.iter().map(|m| !is_feature(&m.name)).collect();
    bare.instances.retain(|i| keep[i.mesh as usize]);
    let s = RenderSettings {
        sampling: SamplingParams { method: Method::Ssaa, ss: 16, ..SamplingParams::default() }.settings().unwrap(),
        ..small_settings(size, size)
    };
    let render = |scene: Scene| {
        let mut r = renderer(BackendChoice::Bvh, scene);
        let f = r.render(&s).unwrap();
        assert_no_validation_messages(&r);
        f.image
    };
    let (with, without) = (render(scene.clone()), render(bare));
    save_for_inspection(&with, "suite-thin-ssaa16");
    let diff = |x: u32, y: u32| {
        let (p, q) = (with.pixel(x, y), without.pixel(x, y));
        (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0)
    };
    // Features closer than a 128² pixel (the four slats of one width) are judged as a group; a
    // group's pixels within a pixel of another group's (a rail across the slats) are left out.
    type Pixels = Vec<(u32, u32)>;
    let mut groups: Vec<(String, f32, Pixels)> = Vec::new();
    for f in thin_features() {
        let key = if f.name.starts_with("slat") { format!("slats {} px", f.width_px) } else { f.name.clone() };
        let pixels = footprint(&scene, size, f.a, f.b);
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.2.extend(pixels),
            None => groups.push((key, f.width_px, pixels)),
        }
    }
    let near = |p: (u32, u32), q: &(u32, u32)| p.0.abs_diff(q.0) <= 1 && p.1.abs_diff(q.1) <= 1;
    let mut report = Vec::new();
    let mut means = std::collections::BTreeMap::<char, Vec<f64>>::new();
    for (k, (name, width, pixels)) in groups.iter().enumerate() {
        let own: Vec<(u32, u32)> = pixels
            .iter()
            .copied()
            .filter(|&p| !groups.iter().enumerate().any(|(j, g)| j != k && g.2.iter().any(|q| near(p, q))))
            .collect();
        assert!(own.len() >= 3, "{name}: only {} pixels of its own", own.len());
        let peak = own.iter().map(|&(x, y)| diff(x, y)).max().unwrap_or(0);
        let mean = own.iter().map(|&(x, y)| f64::from(diff(x, y))).sum::<f64>() / own.len() as f64;
        report.push(format!("{name} ({width} px at 512²): {} pixels, peak {peak}, mean {mean:.1}", own.len()));
        // A dark feature over a lit wall darkens its pixels by its coverage: 1/16 of a 128² pixel
        // for the 0.25 px ones, still a few 8-bit steps.
        assert!(peak >= 3, "{name} ({width} px at 512²) not visible: {report:#?}");
        if let Some(kind) = name.strip_prefix("wire_").and_then(|r| r.chars().next()) {
            means.entry(kind).or_default().push(mean);
        } else if name.starts_with("slats") {
            means.entry('s').or_default().push(mean);
        }
    }
    eprintln!("{}", report.join("\n"));
    // Wider features darken more (coverage 1/16, 1/8, 1/4, 1/2, 1 of a pixel): horizontal,
    // hanging and diagonal wires (h, v, d) and the slat groups (s) alike.
    for (kind, m) in &means {
        assert!(m.windows(2).all(|w| w[1] > w[0]), "{kind}: {m:?}\n{report:#?}");
    }
}

/// A host twin of `Renderer::edge_mask` by materials alone: SSAA at `factor`, the first-hit
/// material of every sample read back, the pixels whose samples hit more than one material (a
/// miss counts as one more). The GPU mask also tells objects of one material apart, so it holds
/// every pixel this one does.
fn edge_mask_by_materials(
    renderer: &mut Renderer,
    settings: &RenderSettings,
    factor: u32,
) -> anyhow::Result<Vec<bool>> {
    let s = RenderSettings {
        sampling: SamplingSettings {
            scheme: Scheme::Ssaa { ss: factor },
            offset: [0.0, 0.0],
            ..settings.sampling.clone()
        },
        ..settings.clone()
    };
    let (_, capture) = renderer.render_captured(&s)?;
    let level = capture.levels.last().expect("a level");
    let (w, h) = (settings.width, settings.height);
    assert_eq!((level.level.width, level.level.height), (w * factor, h * factor));
    let id = |i: u32, j: u32| level.hit[(j * level.level.width + i) as usize][3];
    let mut mask = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let first = id(x * factor, y * factor);
            let edge = (0..factor * factor).any(|k| id(x * factor + k % factor, y * factor + k / factor) != first);
            mask.push(edge);
        }
    }
    Ok(mask)
}

#[test]
fn missed_features_on_the_thin_scene() {
    use trisample::bench::reference::reference_image;
    use trisample::metrics::{compare_with_map, missed_features};
    let mut r = renderer(BackendChoice::Bvh, thin_scene());
    let s = small_settings(64, 64);
    let cache = tmp_dir("missed");
    let (reference, _) = reference_image(&mut r, &s, 8, &cache).unwrap();
    let edges = r.edge_mask(&s, 8).unwrap();
    let by_materials = edge_mask_by_materials(&mut r, &s, 8).unwrap();
    for (k, (e, m)) in edges.iter().zip(&by_materials).enumerate() {
        assert!(*e || !*m, "pixel {k}: an edge between materials the GPU mask does not hold");
    }
    let edge_share = edges.iter().filter(|&&e| e).count() as f64 / edges.len() as f64;
    // Walls meeting, the light's outline and 34 thin features: a real share of the frame, not all.
    assert!((0.05..0.6).contains(&edge_share), "edge share {edge_share}");
    let mut missed = |method: Method, ss: u32, threshold: f32| {
        let run = RenderSettings {
            // Coverage off: τ = ∞ is then level 0 alone.
            sampling: SamplingParams {
                method,
                ss,
                levels: 3.into(),
                threshold,
                coverage: Some(Coverage::Off),
                ..SamplingParams::from(&s.sampling)
            }
            .settings()
            .unwrap(),
            ..s.clone()
        };
        let f = r.render(&run).unwrap();
        let (_, map) = compare_with_map(&f.image, &reference).unwrap();
        missed_features(&map, &edges)
    };
    let classic = missed(Method::Classic, 1, 0.0);
    let ssaa = missed(Method::Ssaa, 2, 0.0);
    let tri_full = missed(Method::Tri, 2, 0.0);
    let tri_inf = missed(Method::Tri, 2, f32::INFINITY);
    eprintln!("missed features (64², SSAA 8×8 reference): classic {classic:.3}, ssaa S=2 {ssaa:.3}, tri τ=0 {tri_full:.3}, tri τ=∞ {tri_inf:.3}");
    for v in [classic, ssaa, tri_full, tri_inf] {
        assert!((0.0..=1.0).contains(&v));
    }
    // More samples on the edges miss fewer of them; level 0 alone (τ = ∞) misses the most.
    assert!(ssaa < classic, "ssaa {ssaa} vs classic {classic}");
    assert!(tri_full < tri_inf, "tri τ=0 {tri_full} vs τ=∞ {tri_inf}");
    let _ = std::fs::remove_dir_all(cache);
    assert_no_validation_messages(&r);
}

fn trisample(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trisample")).args(args).output().unwrap()
}

#[test]
fn bench_suite_writes_every_file_and_field() {
    let out = tmp_dir("bench");
    let cache = out.join("cache");
    let o = trisample(&[
        "bench",
        "--suite",
        "--validate",
        "--backend",
        "bvh",
        "--width",
        "64",
        "--height",
        "64",
        "--frames",
        "2",
        "--warmup",
        "0",
        "--reference-ss",
        "4",
        "--rules",
        "support",
        // One quad curve (the default at S = 2 adds the rotated grid's): the counts below.
        "--finests",
        "lattice",
        "--thresholds",
        "0,0.05,inf",
        "--baselines",
        "fxaa,selective",
        "--mask-thresholds",
        "0.05",
        "--quiet",
        "--out-dir",
        out.to_str().unwrap(),
        "--cache-dir",
        cache.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("=FLIP ssaa S=2") && stdout.contains("both rgss"), "{stdout}");
    // classic, ssaa, rgss, fxaa, selective at one mask threshold + {quad, tri} × support × 1 L × 3 τ.
    let runs_per_scene = 5 + 2 * 3;
    for scene in SUITE_SCENES {
        let dir = out.join(scene);
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
        for key in
            ["device", "settings", "runs", "equal_quality", "pareto_front", "pareto_front_rays", "reference", "scene"]
        {
            assert!(v.get(key).is_some(), "{scene}/results.json lacks '{key}'");
        }
        assert!(v["reference_floor"]["flip_mean"].as_f64().is_some_and(f64::is_finite), "{scene}: {v}");
        let runs = v["runs"].as_array().unwrap();
        assert_eq!(runs.len(), runs_per_scene, "{scene}");
        for run in runs {
            let m = run.get("missed_features").and_then(|m| m.as_f64());
            assert!(m.is_some_and(|m| (0.0..=1.0).contains(&m)), "{scene}: {run}");
        }
        assert_eq!(runs.last().unwrap()["threshold"], "inf");
        // 2 baselines × 3 curves (quad, tri, selective) × 9 tolerances.
        let eq = v["equal_quality"].as_array().unwrap();
        assert_eq!(eq.len(), 2 * 3 * 9, "{scene}");
        for row in eq {
            for key in [
                "curve",
                "metric",
                "tolerance",
                "threshold",
                "at_sweep_end",
                "fps",
                "speedup",
                "ray_saving",
                "tolerance_unit",
                "psnr_db_tolerance",
                "joint",
                "baseline",
                "met",
                "ray_ratio",
            ] {
                assert!(row.get(key).is_some(), "{scene}: equal_quality row lacks '{key}': {row}");
            }
        }
        let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
        assert_eq!(csv.lines().count(), runs_per_scene + 1);
        // The columns results.csv has always had, then the key columns it gained.
        let header = csv.lines().next().unwrap();
        assert_eq!(header, columns::<ResultsRow>().join(","), "{scene}");
        let old = header.strip_suffix(RESULTS_CSV_GAINED).unwrap_or_else(|| panic!("{scene}: {header}"));
        assert!(old.ends_with("flip_over_0_1,missed_features,within_reference_floor"), "{scene}: {header}");
        for plot in ["tradeoff.png", "tradeoff.svg", "tradeoff_psnr.png", "tradeoff_psnr.svg", "panel.png", "panel.svg"]
        {
            let len = std::fs::metadata(dir.join(plot)).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{scene}/{plot}: {len} bytes");
        }
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "device",
        "driver",
        "vulkan_version",
        "backend",
        "version",
        "git_revision",
        "settings",
        "scenes",
        "methods",
        "runs",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks '{key}'");
    }
    let scenes = s["scenes"].as_array().unwrap();
    assert_eq!(scenes.iter().map(|e| e["name"].as_str().unwrap()).collect::<Vec<_>>(), SUITE_SCENES);
    for e in scenes {
        for key in ["name", "source", "results", "triangles", "reference", "validation_messages", "reference_floor"] {
            assert!(e.get(key).is_some(), "scene entry lacks '{key}': {e}");
        }
        let f = &e["reference_floor"];
        assert!(f["flip_mean"].as_f64().is_some_and(|x| x.is_finite() && x > 0.0), "{e}");
        assert!(f["psnr"].as_f64().is_some_and(f64::is_finite), "{e}");
        assert_eq!(e["validation_messages"], 0);
        assert!(out.join(e["results"].as_str().unwrap()).exists());
    }
    // classic, ssaa, rgss, fxaa, selective, quad, tri on each scene.
    let methods = s["methods"].as_array().unwrap();
    assert_eq!(methods.len(), SUITE_SCENES.len() * 7);
    for m in methods {
        for key in [
            "scene",
            "curve",
            "method",
            "adaptive",
            "runs",
            "pareto",
            "pareto_rays",
            "best_flip_mean",
            "best_psnr",
            "equal_quality",
        ] {
            assert!(m.get(key).is_some(), "method entry lacks '{key}': {m}");
        }
        assert_eq!(m["equal_quality"].as_array().unwrap().len(), 2 * 9);
    }
    // Each scene's fastest run is on its time front; its fewest-rays run on its rays front.
    for scene in SUITE_SCENES {
        assert!(methods.iter().any(|m| m["scene"] == scene && m["pareto"] == true), "{scene}");
        assert!(methods.iter().any(|m| m["scene"] == scene && m["pareto_rays"] == true), "{scene}");
    }
    let runs = s["runs"].as_array().unwrap();
    assert_eq!(runs.len(), SUITE_SCENES.len() * runs_per_scene);
    for run in runs {
        for key in [
            "scene",
            "run",
            "curve",
            "method",
            "threshold",
            "fps",
            "frame_ms",
            "rays_per_pixel",
            "flip_mean",
            "psnr",
            "flip_over_0_1",
            "missed_features",
            "pareto",
            "pareto_rays",
        ] {
            assert!(run.get(key).is_some(), "summary run lacks '{key}': {run}");
        }
    }
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    // Field by field against docs/OUTPUT.md.
    contract::check("summary.json", &contract::json_paths(&s, &[]), true);
    contract::check_csv("summary.csv", &csv);
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("scene,curve,method,adaptive,pareto,pareto_rays,baseline,metric,tolerance"));
    assert_eq!(lines.len(), 1 + methods.len() * 2 * 9);
    let columns = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == columns));
    for plot in ["summary.png", "summary.svg"] {
        let len = std::fs::metadata(out.join(plot)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{plot}: {len} bytes");
    }
    let img = image::open(out.join("summary.png")).unwrap().to_rgb8();
    assert_eq!(img.height(), 30 + 300 * SUITE_SCENES.len() as u32);
    let colours: std::collections::HashSet<_> = img.pixels().map(|p| p.0).collect();
    assert!(colours.len() > 20, "summary plot has {} colours", colours.len());
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn bench_suite_flags_are_checked_before_any_rendering() {
    let e = trisample(&["bench", "--suite", "--suite-only", "cornell,nope"]);
    assert!(!e.status.success());
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(err.contains("--suite-only nope: not a suite scene") && err.contains("stripes"), "{err}");
    let e = trisample(&["bench", "--suite", "--suite-scenes", "/nonexistent/a.glb"]);
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(!e.status.success() && err.contains("--suite-scenes /nonexistent/a.glb"), "{err}");
    let e = trisample(&["bench", "--suite", "--scene", "scenes/checker.gltf"]);
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(!e.status.success() && err.contains("--suite-scenes instead"), "{err}");
    // The suite flags need --suite.
    let e = trisample(&["bench", "--suite-only", "thin"]);
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("--suite"));
}
