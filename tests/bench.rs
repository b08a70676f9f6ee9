//! `trisample bench` on tiny frames: valid JSON with every documented field, CSV rows, plots;
//! the reference equals direct SSAA; the monotonicity the sweep must show.

mod common;

use common::*;
use std::process::Command;
use trisample::bench::reference::reference_image;
use trisample::metrics::compare;
use trisample::render::{BackendChoice, RenderSettings};
use trisample::sampling::{Method, SamplingParams};
use trisample::scene::cornell_box;

#[test]
fn sub_frame_reference_is_the_mean_of_classic_frames_at_its_positions() {
    use trisample::bench::reference::pattern::sub_frame_offset;
    use trisample::bench::reference::ReferencePattern;
    use trisample::tonemap::display;
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let s = small_settings(32, 32);
    let dir = std::env::temp_dir().join(format!("trisample-ref-{}", std::process::id()));
    let (reference, cached) = reference_image(&mut r, &s, 4, &dir).unwrap();
    assert!(!cached);
    // Host twin: one classic frame a pattern position, averaged in linear radiance.
    let mut sum = vec![[0.0f64; 3]; 32 * 32];
    for p in ReferencePattern::new(4).positions() {
        let mut one = RenderSettings {
            sampling: SamplingParams { method: Method::Classic, ..Default::default() }.settings().unwrap(),
            ..s.clone()
        };
        one.sampling.offset = sub_frame_offset(p);
        let f = r.render(&one).unwrap();
        for (acc, px) in sum.iter_mut().zip(&f.hdr) {
            (0..3).for_each(|k| acc[k] += f64::from(px[k]));
        }
    }
    // Same sums in another order, then the same display transform: at most one 8-bit step.
    let mut far = 0;
    for (a, c) in reference.pixels.iter().zip(&sum) {
        for k in 0..3 {
            let v = (display((c[k] / 16.0) as f32, s.exposure) * 255.0 + 0.5).floor().clamp(0.0, 255.0) as i32;
            assert!((i32::from(a[k]) - v).abs() <= 1, "{a:?} vs {c:?}");
            far += usize::from(i32::from(a[k]) != v);
        }
    }
    assert!(far < 32, "{far} channels off by one step");
    let (again, cached) = reference_image(&mut r, &s, 4, &dir).unwrap();
    assert!(cached, "second call must come from the cache");
    assert_eq!(again, reference);
    let _ = std::fs::remove_dir_all(dir);
    assert_no_validation_messages(&r);
}

/// A 32² sweep of quad and tri on the lattice at L = 3, colour contrast, no coverage or
/// baselines, over `thresholds`, writing into `dir`.
fn small_sweep(dir: &std::path::Path, thresholds: Vec<f32>) -> trisample::bench::BenchSettings {
    use trisample::bench::{Baselines, BenchSettings};
    use trisample::sampling::{Coverage, Finest, Lattice, Metric, Rule};
    BenchSettings {
        frame: small_settings(32, 32),
        frames: 1,
        warmup: 0,
        reference_ss: 4,
        ss: 2,
        thresholds,
        levels: vec![3],
        levels_auto: false,
        rules: vec![Rule::Support],
        lattice: Lattice::Nested,
        finests: vec![Finest::Lattice],
        metrics: vec![Metric::Colour],
        coverages: vec![Coverage::Off],
        baselines: Baselines::NONE,
        exposure_given: false,
        out_dir: dir.join("out"),
        cache_dir: dir.join("cache"),
    }
}

#[test]
fn confirmed_crossings_are_renders_at_their_threshold() {
    use trisample::bench::run_bench;
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let dir = std::env::temp_dir().join(format!("trisample-confirm-{}", std::process::id()));
    let b = small_sweep(&dir, vec![0.0, 0.05, 0.2, f32::INFINITY]);
    let report = run_bench(&mut r, &b, false).unwrap();
    assert!(report.reference_floor.flip_mean.is_finite() && report.reference_floor.flip_mean > 0.0);
    let mut bisected = 0;
    for row in report.all_quality.iter().filter(|e| e.met) {
        assert!(row.confirmed, "{row:?}");
        let Some(tau) = row.threshold else { continue };
        let spec = report.runs.iter().find(|x| x.spec.label() == row.curve).unwrap().spec.clone();
        let s = RenderSettings { sampling: spec.0.clone(), ..b.frame.clone() };
        let s = RenderSettings { sampling: s.sampling.with_threshold(tau as f32), ..s };
        let f = r.render(&s).unwrap();
        // The counters are exact: the row's rays are that render's.
        let rays = f.stats.rays as f64 / (32.0 * 32.0);
        assert_eq!(row.rays_per_pixel, Some(rays), "{row:?}");
        bisected += usize::from(row.estimate.is_some());
    }
    eprintln!("{bisected} rows confirmed by bisection");
    assert!(bisected > 0, "no row needed a bisection: the test shows nothing");
    let _ = std::fs::remove_dir_all(dir);
    assert_no_validation_messages(&r);
}

#[test]
fn error_and_rays_follow_the_threshold() {
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let s = small_settings(48, 48);
    let dir = std::env::temp_dir().join(format!("trisample-mono-{}", std::process::id()));
    let (reference, _) = reference_image(&mut r, &s, 4, &dir).unwrap();
    for method in [Method::Quad, Method::Tri] {
        let full = RenderSettings {
            sampling: SamplingParams { method, levels: 1.into(), ss: 2, ..SamplingParams::from(&s.sampling) }
                .settings()
                .unwrap(),
            ..s.clone()
        };
        let full_frame = r.render(&full).unwrap();
        let mut last_rays = u64::MAX;
        let mut last_err = 0.0f64;
        for (k, tau) in [0.0f32, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, f32::INFINITY].into_iter().enumerate() {
            let a = RenderSettings {
                sampling: SamplingParams {
                    method,
                    levels: 3.into(),
                    ss: 2,
                    threshold: tau,
                    ..SamplingParams::from(&s.sampling)
                }
                .settings()
                .unwrap(),
                ..s.clone()
            };
            let f = r.render(&a).unwrap();
            let err = compare(&f.image, &reference).unwrap();
            if k == 0 {
                // τ = 0 traces every finest position of the default pattern (the rotated grid)
                // once, at the very positions the one-level frame uses: the same image.
                assert!(f.image == full_frame.image, "{method:?}: τ = 0 is not full sampling");
            }
            assert!(f.stats.rays <= last_rays, "{method:?}: rays rose at τ={tau}");
            // Error must not fall as τ rises: fewer traced samples, more interpolated. It need not
            // be strictly monotone — an interpolated sample can land nearer the reference's box
            // average than the traced point it replaces — so 1 % of the error may be given back
            // (the image is deterministic: this is not noise). Measured here it rises at every
            // step, by 0.15 % at the smallest (quad, τ 0.005 → 0.01).
            assert!(
                err.flip_mean >= last_err * 0.99,
                "{method:?}: FLIP fell from {last_err} to {} as τ rose to {tau}",
                err.flip_mean
            );
            last_rays = f.stats.rays;
            last_err = err.flip_mean;
        }
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn bench_writes_json_csv_and_plots() {
    let out = std::env::temp_dir().join(format!("trisample-bench-{}", std::process::id()));
    let cache = out.join("cache");
    let o = Command::new(env!("CARGO_BIN_EXE_trisample"))
        .args([
            "bench",
            "--backend",
            "bvh",
            "--width",
            "24",
            "--height",
            "16",
            "--frames",
            "2",
            "--warmup",
            "1",
            "--reference-ss",
            "4",
        ])
        .args([
            "--thresholds",
            "0,0.05,inf",
            "--levels",
            "auto,3",
            "--quiet",
            "--out-dir",
            out.to_str().unwrap(),
            "--cache-dir",
            cache.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    // Field by field against docs/OUTPUT.md (timing.passes is keyed by pass name).
    contract::check("results.json", &contract::json_paths(&v, &["runs[].timing.passes"]), true);
    contract::check_csv("results.csv", &std::fs::read_to_string(out.join("results.csv")).unwrap());
    for key in [
        "device",
        "driver",
        "backend",
        "version",
        "git_revision",
        "vulkan_version",
        "settings",
        "runs",
        "equal_quality",
        "pareto_front",
        "reference",
        "reference_floor",
    ] {
        assert!(v.get(key).is_some(), "results.json lacks '{key}'");
    }
    for key in ["flip_mean", "psnr", "mse", "unconverged_share"] {
        let f = &v["reference_floor"][key];
        assert!(f.as_f64().is_some_and(f64::is_finite) || f == "inf", "reference_floor.{key}: {f}");
    }
    assert_eq!(v["reference"]["method"], "sheared");
    for row in v["equal_quality"].as_array().unwrap() {
        for key in ["confirmed", "within_reference_floor", "estimate", "bracket"] {
            assert!(row.get(key).is_some(), "equal_quality row lacks '{key}': {row}");
        }
        assert!(row["met"] == false || row["confirmed"] == true, "a met row that was not rendered: {row}");
    }
    // `--levels auto,3`: the number, and auto's L for each pattern (3 at S = 2: one L).
    assert_eq!(
        (v["settings"]["levels"].clone(), v["settings"]["levels_auto"].clone()),
        (serde_json::json!([3]), true.into())
    );
    let runs = v["runs"].as_array().unwrap();
    // classic, ssaa, rgss; fxaa, upscale ×2 bilinear and edge, checkerboard, selective at 4 mask
    // thresholds; {quad, tri} × {lattice, rgss (the default --finests at S = 2)} × {parent,
    // support, straddle} × 1 L × 3 τ.
    assert_eq!(runs.len(), 3 + (1 + 2 + 1 + 4) + 4 * 3 * 3);
    assert_eq!(runs.iter().filter(|r| r["finest"] == "rgss").count(), 2 * 3 * 3);
    assert_eq!(runs.iter().filter(|r| r["rule"] == "straddle").count(), 4 * 3);
    for m in ["fxaa", "upscale", "checkerboard", "selective"] {
        assert!(runs.iter().any(|r| r["method"] == m), "no {m} run");
    }
    let upscales: Vec<_> = runs.iter().filter(|r| r["method"] == "upscale").collect();
    assert_eq!(upscales.iter().map(|r| r["upscaler"].as_str().unwrap()).collect::<Vec<_>>(), ["bilinear", "edge"]);
    assert!(upscales.iter().all(|r| r["scale"] == 2.0));
    assert!(runs.iter().filter(|r| r["method"] == "selective").all(|r| r["selective_samples"] == 8));
    assert!(runs.iter().all(|r| r["missed_features"].as_f64().is_some_and(|m| (0.0..=1.0).contains(&m))));
    for run in runs {
        for key in [
            "method",
            "rule",
            "lattice",
            "levels",
            "ss",
            "threshold",
            "fps",
            "frame_ms",
            "gpu_ms",
            "rays_per_pixel",
            "samples_per_pixel",
            "flip_mean",
            "psnr",
            "within_reference_floor",
        ] {
            assert!(run.get(key).is_some(), "run lacks '{key}': {run}");
        }
        assert!(run["fps"].as_f64().unwrap() > 0.0 && run["rays_per_pixel"].as_f64().unwrap() > 0.0);
    }
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), runs.len() + 1);
    assert!(csv.starts_with(
        "method,rule,lattice,levels,ss,threshold,fps,frame_ms,gpu_ms,rays_per_pixel,samples_per_pixel,flip_mean,psnr"
    ));
    for plot in ["tradeoff.png", "tradeoff.svg", "tradeoff_psnr.png", "tradeoff_psnr.svg"] {
        let len = std::fs::metadata(out.join(plot)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{plot}: {len} bytes");
    }
    // The plot is not blank: many distinct colours.
    let img = image::open(out.join("tradeoff.png")).unwrap().to_rgb8();
    let colours: std::collections::HashSet<_> = img.pixels().map(|p| p.0).collect();
    assert!(colours.len() > 20, "plot has {} colours", colours.len());
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn budget_mode_picks_from_its_calibration() {
    use trisample::bench::budget::{choose, Goal};
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let dir = std::env::temp_dir().join(format!("trisample-budget-{}", std::process::id()));
    let mut s = small_settings(32, 32);
    s.sampling = SamplingParams { method: Method::Tri, ..SamplingParams::from(&s.sampling) }.settings().unwrap();
    // A generous budget: the most accurate calibration point wins.
    let c = choose(&mut r, &s, Goal::BudgetMs(1e9), 1, &dir).unwrap();
    let best = c.calibration.iter().map(|p| p.flip_mean).fold(f64::INFINITY, f64::min);
    assert_eq!(c.predicted_flip, best);
    assert!(c.calibration.len() >= 8 && (2..=4).contains(&c.levels));
    // An error bound between the best and worst points: the fastest point within it wins.
    let worst = c.calibration.iter().map(|p| p.flip_mean).fold(0.0, f64::max);
    let bound = 0.5 * (best + worst);
    let m = choose(&mut r, &s, Goal::MaxError(bound), 1, &dir).unwrap();
    assert!(m.predicted_flip <= bound);
    let fastest_ok =
        m.calibration.iter().filter(|p| p.flip_mean <= bound).map(|p| p.frame_ms).fold(f64::INFINITY, f64::min);
    assert_eq!(m.predicted_frame_ms, fastest_ok);
    // Impossible goals and methods are clear errors.
    let e = choose(&mut r, &s, Goal::BudgetMs(1e-9), 1, &dir).unwrap_err().to_string();
    assert!(e.contains("no configuration fits"), "{e}");
    let e = choose(&mut r, &s, Goal::MaxError(0.0), 1, &dir).unwrap_err().to_string();
    assert!(e.contains("must be a finite positive"), "{e}");
    s.sampling = SamplingParams { method: Method::Classic, ..SamplingParams::from(&s.sampling) }.settings().unwrap();
    assert!(choose(&mut r, &s, Goal::MaxError(0.1), 1, &dir).is_err());
    let _ = std::fs::remove_dir_all(dir);
}

/// `bench --levels auto` (the default) adds, for each finest pattern, the L that puts level 0 two
/// pixels apart at its S, beside the numbers given: 3 for the lattice at S = 2, 4 for N-rooks 8
/// at S = 4.
#[test]
fn levels_auto_sweeps_each_patterns_own_l() {
    use trisample::bench::BenchSettings;
    use trisample::sampling::Finest;
    let b = BenchSettings {
        levels: vec![2],
        levels_auto: true,
        finests: vec![Finest::Lattice, Finest::NRooks8],
        ..small_sweep(std::path::Path::new("unused"), vec![0.05])
    };
    let swept = |b: &BenchSettings, ss: u32| -> Vec<u32> {
        b.specs().iter().filter_map(|s| s.0.adaptive().filter(|a| a.ss == ss).map(|a| a.levels)).collect()
    };
    // quad then tri, each over L ascending.
    assert_eq!(swept(&b, 2), [2, 3, 2, 3]);
    assert_eq!(swept(&b, 4), [2, 4, 2, 4]);
    // A 1×1 frame at S = 4 shrinks to 3 levels (4 → 3 → 2 samples): auto takes 3 there.
    let tiny = BenchSettings { frame: small_settings(1, 1), ..b.clone() };
    assert_eq!(swept(&tiny, 4), [2, 3, 2, 3]);
    let given = BenchSettings { levels_auto: false, ..b };
    assert_eq!(swept(&given, 4), [2, 2]);
}
