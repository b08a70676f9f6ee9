//! `trisample bench` (the speed/accuracy sweep) and `trisample perf` (side-by-side
//! measurements of implementation choices).

use super::args::{named, FrameArgs, GpuArgs, PathArgs, TimingArgs, DEFAULT_PATH_FRAMES};
use super::scene::SceneArgs;
use crate::render::Renderer;
use crate::sampling::{
    Adaptive, Coverage, Finest, Lattice, Levels, Metric, Rule, SamplingParams, Selective, TraceMode,
};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    #[command(flatten)]
    pub gpu: GpuArgs,
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub frame: FrameArgs,
    #[command(flatten)]
    pub timing: TimingArgs,
    /// S of ssaa and of the adaptive methods.
    #[arg(long, default_value_t = Adaptive::DEFAULT.ss)]
    pub ss: u32,
    /// The reference's density F: F×F samples a pixel on a pattern no method shares (four
    /// sheared grids of F/2×F/2); its own error, `reference_floor`, is measured against its
    /// quarters. A power of two from 2 to 64.
    #[arg(long, default_value_t = 16)]
    pub reference_ss: u32,
    /// The τ sweep, comma-separated ("inf" allowed).
    #[arg(long, value_delimiter = ',', default_value = "0,0.005,0.01,0.02,0.05,0.1,0.2,inf")]
    pub thresholds: Vec<f32>,
    /// Levels of the adaptive methods, comma-separated: numbers, and auto (level 0 two pixels
    /// apart at each finest pattern's S, at least 3 levels, as `render`'s default: 3 at S = 1
    /// and 2, 4 at S = 4).
    #[arg(long, value_delimiter = ',', value_parser = Levels::parse, default_value = "auto")]
    pub levels: Vec<Levels>,
    /// Decision rules to sweep, comma-separated.
    #[arg(long, value_parser = named(&Rule::ALL, Rule::name), value_delimiter = ',', default_value = "parent,support,straddle")]
    pub rules: Vec<Rule>,
    #[arg(long, value_parser = named(&Lattice::ALL, Lattice::name), default_value = Adaptive::DEFAULT.lattice.name())]
    pub lattice: Lattice,
    #[arg(long, value_parser = named(&TraceMode::ALL, TraceMode::name), default_value = TraceMode::List.name())]
    pub trace_mode: TraceMode,
    /// The finest patterns to sweep for quad and tri, comma-separated: lattice (at --ss), rgss (the
    /// rotated grid, at S = 2), nrooks16 (N-rooks 16, at S = 4), nrooks8 (N-rooks 8, at S = 4). Default: lattice and rgss at --ss 2,
    /// lattice otherwise.
    #[arg(long, value_parser = named(&Finest::ALL, Finest::name), value_delimiter = ',')]
    pub finests: Vec<Finest>,
    /// Decision metrics to sweep, comma-separated: colour, geometry, both, texture (the CLI's
    /// default).
    #[arg(long, value_parser = named(&Metric::ALL, Metric::name), value_delimiter = ',', default_value = "texture")]
    pub metrics: Vec<Metric>,
    /// Coverage modes to sweep (quad and tri), comma-separated: off, thin (the CLI's default).
    #[arg(long, value_parser = named(&Coverage::ALL, Coverage::name), value_delimiter = ',', default_value = "thin")]
    pub coverages: Vec<Coverage>,
    /// The methods users pick instead to include, comma-separated (fxaa, upscale, checkerboard,
    /// selective; "none" for none).
    #[arg(long, value_delimiter = ',', default_value = "fxaa,upscale,checkerboard,selective")]
    pub baselines: Vec<String>,
    /// upscale factors of the sweep (each with the bilinear and the edge upscaler).
    #[arg(long, value_delimiter = ',', default_value = "2")]
    pub scales: Vec<f32>,
    /// selective supersampling's mask thresholds (its curve).
    #[arg(long, value_delimiter = ',', default_value = "0.02,0.05,0.1,0.2")]
    pub mask_thresholds: Vec<f32>,
    /// selective: supersamples a flagged pixel (4, 8 or 16).
    #[arg(long, default_value_t = Selective::DEFAULT.samples)]
    pub selective_samples: u32,
    #[arg(long, default_value = "results")]
    pub out_dir: PathBuf,
    /// Where reference images are cached (default: $TRISAMPLE_CACHE or ~/.cache/trisample).
    #[arg(long)]
    pub cache_dir: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run the bench on every suite scene (cornell, checker, thin, stripes, highlights, and the
    /// --suite-scenes files) into <out-dir>/<scene>/, then write summary.json, summary.csv and
    /// summary.png/svg into <out-dir>.
    #[arg(long)]
    pub suite: bool,
    /// With --suite: only these built-in scenes, comma-separated, in this order.
    #[arg(long, value_delimiter = ',', requires = "suite")]
    pub suite_only: Vec<String>,
    /// With --suite: glTF files (.gltf/.glb) to add to the suite, comma-separated.
    #[arg(long, value_delimiter = ',', requires = "suite")]
    pub suite_scenes: Vec<PathBuf>,
    /// Temporal mode: render every configuration along this camera path and measure each frame
    /// against its pose's reference, plus tPSNR (flicker); writes temporal.json, temporal.csv and
    /// temporal_frames.csv instead of the still bench's files (--frames and --warmup unused).
    #[command(flatten)]
    pub path: PathArgs,
    /// With --path: animated GIFs of every sequence and of its FLIP maps into <out-dir>/gif/.
    #[arg(long, requires = "path")]
    pub gif: bool,
    /// With --path: capture every frame of the adaptive runs again and report how their
    /// decision changes between frames and how much of the temporal error sits there
    /// (`decision_churn` in temporal.json; slower).
    #[arg(long, requires = "path")]
    pub decision_churn: bool,
    /// With --path: follow every configuration that can reuse history (classic, ssaa, rgss,
    /// quad, tri) with its `--temporal` twin (label "… temporal", `temporal: true`), history reset
    /// at the path's start.
    #[arg(long, requires = "path")]
    pub temporal: bool,
    /// The adaptive runs' decision hysteresis (see `render --hysteresis`); with --path the
    /// decision's stability along the path is what it changes.
    #[arg(long, default_value_t = 0.0)]
    pub hysteresis: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PerfWhat {
    /// Rays/s of the two trace back-ends on the Cornell box (classic).
    Backends,
    /// BVH/AS build time and trace rate at 10k, 100k and 1M triangles, both back-ends.
    Scaling,
    /// Pipelines specialised to the Cornell box's materials vs generic ones.
    Specialise,
    /// Refined levels traced from a compacted list vs a thread per sample.
    Compaction,
    /// Per-pass GPU time, non-trace share, level memory and sample-store traffic of classic,
    /// ssaa and quad/tri at τ = 0, 0.05, 0.2 (Cornell box).
    Overhead,
}

#[derive(Args, Debug, Clone)]
pub struct PerfArgs {
    #[arg(value_enum)]
    pub what: PerfWhat,
    #[command(flatten)]
    pub gpu: GpuArgs,
    #[command(flatten)]
    pub frame: FrameArgs,
    #[command(flatten)]
    pub timing: TimingArgs,
    /// Triangle counts for `scaling`.
    #[arg(long, value_delimiter = ',', default_value = "10000,100000,1000000")]
    pub triangles: Vec<usize>,
    /// τ values for `compaction`.
    #[arg(long, value_delimiter = ',', default_value = "0.01,0.05,0.2")]
    pub thresholds: Vec<f32>,
    /// Levels of quad and tri in `compaction` and `overhead`: a number, or auto (level 0 two
    /// pixels apart, `render`'s default; 3 at the default S = 2), fitted to the frame.
    #[arg(long, value_parser = Levels::parse, default_value = "auto")]
    pub levels: Levels,
    /// For `backends`: a glTF scene (.gltf or .glb) instead of the Cornell box, with its camera
    /// and the default lights choice (`render --scene`'s).
    #[arg(long)]
    pub scene: Option<PathBuf>,
}

pub fn bench(a: &BenchArgs) -> Result<()> {
    check_bench_flags(a)?;
    a.timing.validate()?;
    let settings = bench_settings(a)?;
    if a.path.path.is_some() {
        return temporal(a, &settings);
    }
    if a.suite {
        return suite(a, &settings);
    }
    still(a, settings)
}

/// Refuses flag combinations the sweep cannot honour, before anything is loaded.
fn check_bench_flags(a: &BenchArgs) -> Result<()> {
    if a.suite
        && (a.scene.scene.is_some()
            || a.scene.camera.is_some()
            || a.scene.look_from.is_some()
            || a.scene.look_at.is_some()
            || a.scene.fov.is_some())
    {
        anyhow::bail!("--suite runs its own scenes with their cameras: add files with --suite-scenes instead of --scene/--camera/--look-from/--look-at/--fov");
    }
    if a.thresholds.iter().any(|t| t.is_nan() || *t < 0.0) {
        anyhow::bail!("--thresholds {:?}: every τ must be >= 0 (inf allowed)", a.thresholds);
    }
    Ok(())
}

/// The sweep's settings from the flags, shared by the still, suite and temporal benches.
fn bench_settings(a: &BenchArgs) -> Result<crate::bench::BenchSettings> {
    let baselines = baselines(a)?;
    // The flags the sweep shares, checked as `render` checks them; the frame keeps the parts
    // every configuration shares (trace mode, hysteresis; temporal asks for the twins).
    let shared = SamplingParams {
        ss: a.ss,
        lattice: a.lattice,
        trace_mode: a.trace_mode,
        temporal: a.temporal,
        hysteresis: a.hysteresis,
        selective_samples: a.selective_samples,
        ..SamplingParams::default()
    };
    let frame = a.frame.settings(shared.settings()?);
    frame.validate()?;
    Ok(crate::bench::BenchSettings {
        frame,
        frames: a.timing.frames,
        warmup: a.timing.warmup,
        reference_ss: a.reference_ss,
        ss: a.ss,
        thresholds: a.thresholds.clone(),
        levels: a.levels.iter().filter_map(|&l| if let Levels::Given(n) = l { Some(n) } else { None }).collect(),
        levels_auto: a.levels.contains(&Levels::Auto),
        rules: a.rules.clone(),
        lattice: a.lattice,
        finests: finests(a),
        metrics: a.metrics.clone(),
        coverages: a.coverages.clone(),
        baselines,
        exposure_given: a.frame.exposure.is_some(),
        out_dir: a.out_dir.clone(),
        cache_dir: a.cache_dir.clone().unwrap_or_else(crate::bench::reference::default_cache_dir),
    })
}

/// The still bench on the one scene: the sweep, its report (JSON or tables), then the
/// validation layer's verdict.
fn still(a: &BenchArgs, mut settings: crate::bench::BenchSettings) -> Result<()> {
    use crate::bench::run_bench;
    let scene = a.scene.load_scene(a.frame.exposure)?;
    settings.frame.exposure = super::scene::choose_exposure(a.frame.exposure, &scene);
    let mut renderer = Renderer::new(&a.gpu.desc(), a.frame.backend, scene)?;
    let report = run_bench(&mut renderer, &settings, !a.quiet && !a.gpu.json)?;
    let validation = renderer.gpu().validation().count();
    if a.gpu.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_still_report(a, &report);
    }
    if a.gpu.validate && validation > 0 {
        anyhow::bail!("the validation layer reported {validation} message(s); see the log");
    }
    Ok(())
}

/// The still bench's report as tables, and where its files went.
fn print_still_report(a: &BenchArgs, report: &crate::bench::BenchReport) {
    use crate::bench::output;
    println!(
        "{} ({}), back-end {}, {}x{}, {} frames after {} warm-up",
        report.provenance.device,
        report.provenance.driver,
        report.provenance.backend,
        a.frame.width,
        a.frame.height,
        a.timing.frames,
        a.timing.warmup
    );
    print!("{}", output::floor_line(&report.reference_floor));
    print!("{}", output::table(&report.runs));
    println!("\nequal quality against ssaa S={}:", a.ss);
    print!("{}", output::equal_quality_table(&report.equal_quality));
    println!("wrote {}/results.json, results.csv, tradeoff.png/svg, tradeoff_psnr.png/svg", a.out_dir.display());
}

/// `bench --path`: the temporal bench, on the scene or (with --suite) on every suite scene into
/// <out-dir>/<scene>/.
fn temporal(a: &BenchArgs, settings: &crate::bench::BenchSettings) -> Result<()> {
    use crate::bench::temporal::{run_temporal, table, TemporalSettings};
    let scenes = if a.suite {
        crate::bench::suite::suite_scenes(&a.suite_only, &a.suite_scenes)?
            .into_iter()
            .map(|s| (Some(s.name), s.scene))
            .collect()
    } else {
        vec![(None, a.scene.load_scene(a.frame.exposure)?)]
    };
    // Every path (a file too) is read and checked before anything renders.
    let mut jobs = Vec::new();
    for (name, scene) in scenes {
        let (path, frames) = a.path.camera_path(&scene.camera, |_| DEFAULT_PATH_FRAMES)?.expect("--path given");
        path.poses(frames)?;
        jobs.push((name, scene, path, frames));
    }
    let mut messages = 0;
    let mut reports = Vec::new();
    for (name, scene, path, frames) in jobs {
        let out_dir = match &name {
            Some(n) => settings.out_dir.join(n),
            None => settings.out_dir.clone(),
        };
        let t = TemporalSettings {
            bench: crate::bench::BenchSettings { out_dir: out_dir.clone(), ..settings.clone() },
            path: path.name(),
            path_frames: frames,
            gif: a.gif,
            decision_churn: a.decision_churn,
        };
        let mut renderer = Renderer::new(&a.gpu.desc(), a.frame.backend, scene)?;
        let progress = !a.quiet && !a.gpu.json;
        if progress {
            if let Some(n) = &name {
                eprintln!("scene {n}");
            }
        }
        let report = run_temporal(&mut renderer, &t, &path, progress)?;
        messages += renderer.gpu().validation().count();
        if !a.gpu.json {
            println!(
                "{} ({}), back-end {}, {}x{}, scene {}, path {} over {frames} frames",
                report.provenance.device,
                report.provenance.driver,
                report.provenance.backend,
                a.frame.width,
                a.frame.height,
                report.scene,
                report.settings.path
            );
            print!("{}", crate::bench::output::floor_line(&report.reference_floor));
            print!("{}", table(&report.runs));
            println!(
                "wrote {}/temporal.json, temporal.csv, temporal_frames.csv{}",
                out_dir.display(),
                if a.gif { ", gif/" } else { "" }
            );
        }
        reports.push(report);
    }
    if a.gpu.json {
        let v = if a.suite { serde_json::to_value(&reports)? } else { serde_json::to_value(&reports[0])? };
        println!("{}", serde_json::to_string_pretty(&v)?);
    }
    if a.gpu.validate && messages > 0 {
        anyhow::bail!("the validation layer reported {messages} message(s); see the log");
    }
    Ok(())
}

/// `bench --suite`: every suite scene, then the summary.
fn suite(a: &BenchArgs, settings: &crate::bench::BenchSettings) -> Result<()> {
    use crate::bench::{suite, summary};
    let scenes = suite::suite_scenes(&a.suite_only, &a.suite_scenes)?;
    let names: Vec<String> = scenes.iter().map(|s| s.name.clone()).collect();
    let summary = suite::run_suite(&a.gpu.desc(), a.frame.backend, scenes, settings, !a.quiet && !a.gpu.json)?;
    if a.gpu.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "{} ({}), back-end {}, {}x{}, {} frames after {} warm-up, scenes {}",
            summary.provenance.device,
            summary.provenance.driver,
            summary.provenance.backend,
            a.frame.width,
            a.frame.height,
            a.timing.frames,
            a.timing.warmup,
            names.join(", ")
        );
        for sc in &summary.scenes {
            print!("{:<12} {}", sc.name, crate::bench::output::floor_line(&sc.reference_floor));
        }
        println!("\nequal quality (exact: FLIP <= baseline's, PSNR >= baseline's): fps ratio, ray ratio at a render of that τ; front T = time, R = rays; ≈floor: the reference cannot decide it");
        print!("{}", summary::table(&summary, 0.0, 0.0, false));
        println!("\nequal quality within FLIP +10 %, PSNR -0.5 dB:");
        print!("{}", summary::table(&summary, 0.10, 0.5, false));
        println!(
            "wrote {0}/summary.json, summary.csv, summary.png/svg and {0}/<scene>/results.json, results.csv, tradeoff*.png/svg, panel.png/svg",
            a.out_dir.display()
        );
    }
    let messages: u64 = summary.scenes.iter().map(|s| s.validation_messages).sum();
    if a.gpu.validate && messages > 0 {
        anyhow::bail!("the validation layer reported {messages} message(s); see the log");
    }
    Ok(())
}

pub fn perf(a: &PerfArgs) -> Result<()> {
    use crate::bench::perf;
    a.timing.validate()?;
    let params = SamplingParams { levels: a.levels, ..SamplingParams::default() };
    let s = a.frame.settings(params.settings()?);
    s.validate()?;
    let desc = a.gpu.desc();
    if a.scene.is_some() && a.what != PerfWhat::Backends {
        anyhow::bail!("--scene: only `perf backends` takes a scene; the others measure built-in scenes");
    }
    let scene = match &a.scene {
        Some(path) => {
            let label = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into());
            let args = SceneArgs { scene: Some(path.clone()), ..SceneArgs::default() };
            // perf renders at exposure 1.
            Some((format!("{label} classic"), args.load_scene(Some(1.0))?))
        }
        None => None,
    };
    let rows = match a.what {
        PerfWhat::Overhead => return overhead(a, &s, &params),
        PerfWhat::Backends => perf::backends(&desc, &s, scene, a.timing.warmup, a.timing.frames)?,
        PerfWhat::Scaling => perf::scaling(&desc, &s, &a.triangles, a.timing.warmup, a.timing.frames)?,
        PerfWhat::Specialise => perf::specialise(&desc, &s, a.timing.warmup, a.timing.frames)?,
        PerfWhat::Compaction => perf::compaction(&desc, &s, &params, &a.thresholds, a.timing.warmup, a.timing.frames)?,
    };
    if a.gpu.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", perf::table(&rows));
    }
    Ok(())
}

fn overhead(a: &PerfArgs, s: &crate::render::RenderSettings, p: &SamplingParams) -> Result<()> {
    use crate::bench::overhead;
    let rows = overhead::overhead(&a.gpu.desc(), s, p, a.timing.warmup, a.timing.frames)?;
    if a.gpu.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", overhead::table(&rows));
    }
    Ok(())
}

/// `--baselines`, `--scales`, `--mask-thresholds`, `--selective-samples`, checked.
fn baselines(a: &BenchArgs) -> Result<crate::bench::Baselines> {
    let known = ["fxaa", "upscale", "checkerboard", "selective", "none"];
    if let Some(bad) = a.baselines.iter().find(|b| !known.contains(&b.as_str())) {
        anyhow::bail!("--baselines: '{bad}' is not one of {}", known.join(", "));
    }
    let has = |name: &str| a.baselines.iter().any(|b| b == name);
    if let Some(s) = a.scales.iter().find(|s| !(s.is_finite() && (1.0..=8.0).contains(*s))) {
        anyhow::bail!("--scales: {s} is not an upscale factor from 1 to 8");
    }
    if let Some(t) = a.mask_thresholds.iter().find(|t| t.is_nan() || **t < 0.0) {
        anyhow::bail!("--mask-thresholds: {t} must be >= 0 (inf allowed)");
    }
    if ![4, 8, 16].contains(&a.selective_samples) {
        anyhow::bail!("--selective-samples {}: 4, 8 or 16", a.selective_samples);
    }
    Ok(crate::bench::Baselines {
        fxaa: has("fxaa"),
        checkerboard: has("checkerboard"),
        scales: if has("upscale") { a.scales.clone() } else { Vec::new() },
        mask_thresholds: if has("selective") { a.mask_thresholds.clone() } else { Vec::new() },
        selective_samples: a.selective_samples,
    })
}

/// `--finests`, or its default: the paper's lattice, and the rotated grid where S = 2.
fn finests(a: &BenchArgs) -> Vec<Finest> {
    match (a.finests.is_empty(), a.ss) {
        (false, _) => a.finests.clone(),
        (true, 2) => vec![Finest::Lattice, Finest::Rgss],
        (true, _) => vec![Finest::Lattice],
    }
}
