//! `trisample bench`: the speed/accuracy trade, measured. For each configuration (classic, ssaa,
//! rgss, and the adaptive methods over a τ sweep) time N frames after warm-up and compare the
//! image with a high-factor SSAA reference (FLIP, PSNR); write a table, results.json,
//! results.csv and the trade-off plots.

pub mod budget;
pub mod confirm;
pub mod csv;
pub mod output;
pub mod overhead;
pub mod perf;
pub mod plot;
pub mod quality;
pub mod reference;
pub mod suite;
pub mod summary;
pub mod temporal;
pub mod timing;

use crate::metrics::{compare_with_map, missed_features, ErrorMetrics};
use crate::render::{RenderSettings, Renderer};
use crate::sampling::{
    Adaptive, Coverage, Finest, Grid, Lattice, Levels, Metric, Rule, SamplingSettings, Scheme, Selective, Upscale,
    Upscaler,
};
use anyhow::Result;
use reference::ReferenceFloor;
use std::path::PathBuf;
use timing::{time_frames, Timing};

/// One configuration of the sweep: its whole sampling. In results it is written as its key
/// (`SamplingSettings::key`: method, rule, lattice, levels, ss, threshold, …), flattened into
/// the row.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec(pub SamplingSettings);

impl std::ops::Deref for RunSpec {
    type Target = SamplingSettings;
    fn deref(&self) -> &SamplingSettings {
        &self.0
    }
}

impl serde::Serialize for RunSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.0.key().serialize(s)
    }
}

impl RunSpec {
    /// The curve's parameter: τ for quad and tri, the mask threshold for selective, 0 for the
    /// methods with no curve.
    pub fn threshold(&self) -> f32 {
        self.0.threshold().unwrap_or(0.0)
    }

    /// The same configuration at threshold `t` (a point between two of the sweep's).
    pub fn at_threshold(&self, t: f32) -> RunSpec {
        RunSpec(self.0.with_threshold(t))
    }
}

/// The methods users pick instead that a sweep includes (`--baselines`), and their parameters.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Baselines {
    pub fxaa: bool,
    pub checkerboard: bool,
    /// upscale factors, each with the bilinear and the edge upscaler.
    pub scales: Vec<f32>,
    /// selective supersampling's mask thresholds (its curve), empty for none.
    #[serde(serialize_with = "output::f32s_finite_or_string")]
    pub mask_thresholds: Vec<f32>,
    pub selective_samples: u32,
}

impl Default for Baselines {
    fn default() -> Self {
        Baselines {
            fxaa: true,
            checkerboard: true,
            scales: vec![2.0],
            mask_thresholds: vec![0.02, 0.05, 0.1, 0.2],
            selective_samples: 8,
        }
    }
}

impl Baselines {
    /// fxaa, each scale with the bilinear and the edge upscaler, checkerboard, selective over its
    /// mask thresholds: in that order.
    pub fn schemes(&self) -> Vec<Scheme> {
        let mut out = Vec::new();
        if self.fxaa {
            out.push(Scheme::Fxaa);
        }
        for &scale in &self.scales {
            for upscaler in [Upscaler::Bilinear, Upscaler::Edge] {
                out.push(Scheme::Upscale(Upscale { scale, upscaler, ..Upscale::DEFAULT }));
            }
        }
        if self.checkerboard {
            out.push(Scheme::Checkerboard);
        }
        for &mask_threshold in &self.mask_thresholds {
            out.push(Scheme::Selective(Selective { samples: self.selective_samples, mask_threshold }));
        }
        out
    }

    pub const NONE: Baselines = Baselines {
        fxaa: false,
        checkerboard: false,
        scales: Vec::new(),
        mask_thresholds: Vec::new(),
        selective_samples: 8,
    };
}

/// What one configuration measured (the `runs` entries of results.json).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunResult {
    #[serde(flatten)]
    pub spec: RunSpec,
    pub fps: f64,
    pub frame_ms: f64,
    pub frame_ms_min: f64,
    pub frame_ms_max: f64,
    pub gpu_ms: f64,
    pub trace_ms: f64,
    /// Share of GPU time outside trace passes.
    pub non_trace_share: f64,
    pub rays_per_pixel: f64,
    pub samples_per_pixel: f64,
    pub flip_mean: f64,
    #[serde(serialize_with = "output::finite_or_string")]
    pub psnr: f64,
    pub flip_over_0_1: f64,
    /// Share of the reference's edge pixels whose FLIP exceeds 0.1; None (JSON null) until the
    /// object-id edge mask at the reference's rate exists (see `run_bench`).
    pub missed_features: Option<f64>,
    pub level_bytes: u64,
    pub timing: Timing,
    /// Its FLIP or its PSNR is within the reference's floor: it cannot be told from the
    /// reference, nor ranked against another run within the floor.
    pub within_reference_floor: bool,
}

/// What to sweep and how.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchSettings {
    pub frame: RenderSettings,
    pub frames: usize,
    pub warmup: usize,
    pub reference_ss: u32,
    /// S of ssaa and of the adaptive methods.
    pub ss: u32,
    #[serde(serialize_with = "output::f32s_finite_or_string")]
    pub thresholds: Vec<f32>,
    /// The numbers of levels `--levels` gave.
    pub levels: Vec<u32>,
    /// `--levels` held auto: each finest pattern also runs at the L that puts level 0 two pixels
    /// apart at its S, at least 3 (`sampling::levels::auto_levels`).
    pub levels_auto: bool,
    pub rules: Vec<Rule>,
    pub lattice: Lattice,
    /// The finest patterns to sweep (quad and tri; a pattern that holds its own S runs at it).
    pub finests: Vec<Finest>,
    /// Decision metrics to sweep (quad and tri).
    pub metrics: Vec<Metric>,
    /// Coverage modes to sweep (quad and tri).
    pub coverages: Vec<Coverage>,
    pub baselines: Baselines,
    /// `--exposure` was given: it holds for every scene (else files added to a suite take
    /// their metered exposure).
    pub exposure_given: bool,
    pub out_dir: PathBuf,
    pub cache_dir: PathBuf,
}

impl BenchSettings {
    /// The configurations: classic, ssaa and rgss; the methods users pick instead; then each
    /// adaptive method × finest × coverage × metric × rule × L over τ.
    pub fn specs(&self) -> Vec<RunSpec> {
        // The frame's shared sampling parts (hysteresis, trace mode); reuse only on the twins.
        let spec = |scheme| RunSpec(SamplingSettings { scheme, temporal: false, ..self.frame.sampling.clone() });
        let mut specs: Vec<RunSpec> = [Scheme::Classic, Scheme::Ssaa { ss: self.ss }, Scheme::Rgss]
            .into_iter()
            .chain(self.baselines.schemes())
            .map(spec)
            .collect();
        specs.extend(self.adaptive_schemes().into_iter().map(spec));
        if self.frame.sampling.temporal {
            specs = with_temporal_twins(specs);
        }
        specs
    }

    /// The levels swept at S = `ss` on `grid`: those given and, with `levels_auto`, auto's (no
    /// more than the frame's levels can shrink to), ascending and once each.
    fn levels_at(&self, ss: u32, grid: Grid) -> Vec<u32> {
        let (w, h) = (self.frame.width, self.frame.height);
        let auto = self.levels_auto.then(|| Levels::Auto.for_frame(ss, w, h, grid == Grid::Tri));
        let mut out: Vec<u32> = self.levels.iter().copied().chain(auto).collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The adaptive sweep: quad and tri × each finest pattern asked for (at the S it holds; the
    /// lattice at `ss`) × coverage × metric × rule × L × τ.
    fn adaptive_schemes(&self) -> Vec<Scheme> {
        let grids = [Grid::Quad, Grid::Tri].into_iter().flat_map(|g| self.finests.iter().map(move |&f| (g, f)));
        let mut out = Vec::new();
        for (grid, finest) in grids {
            let ss = finest.ss().unwrap_or(self.ss);
            for &coverage in &self.coverages {
                for &metric in &self.metrics {
                    for &rule in &self.rules {
                        for levels in self.levels_at(ss, grid) {
                            for &threshold in &self.thresholds {
                                let a = Adaptive {
                                    grid,
                                    ss,
                                    levels,
                                    threshold,
                                    rule,
                                    lattice: self.lattice,
                                    finest,
                                    metric,
                                    coverage,
                                };
                                out.push(Scheme::Adaptive(a));
                            }
                        }
                    }
                }
            }
        }
        out
    }
}

/// Each configuration that can reuse history followed by its temporal twin (`bench --path
/// --temporal`): the same rays with and without history, side by side.
fn with_temporal_twins(specs: Vec<RunSpec>) -> Vec<RunSpec> {
    let mut out = Vec::with_capacity(specs.len() * 2);
    for spec in specs {
        let twin =
            spec.method().supports_temporal().then(|| RunSpec(SamplingSettings { temporal: true, ..spec.0.clone() }));
        out.push(spec);
        out.extend(twin);
    }
    out
}

/// Measures one configuration against the reference; `edges` (one bool per screen pixel: the
/// reference's edge pixels) gives its missed-features share.
pub fn measure(
    r: &mut Renderer,
    b: &BenchSettings,
    spec: &RunSpec,
    reference: &crate::image_io::Rgba8Image,
    edges: Option<&[bool]>,
) -> Result<RunResult> {
    let s = RenderSettings { sampling: spec.0.clone(), ..b.frame.clone() };
    let (timing, frame) = time_frames(r, &s, b.warmup, b.frames)?;
    let (ErrorMetrics { flip_mean, psnr, flip_over_0_1, .. }, flip) = compare_with_map(&frame.image, reference)?;
    let pixels = f64::from(s.width) * f64::from(s.height);
    Ok(RunResult {
        spec: spec.clone(),
        fps: timing.fps(),
        frame_ms: timing.frame_ms.median,
        frame_ms_min: timing.frame_ms.min,
        frame_ms_max: timing.frame_ms.max,
        gpu_ms: timing.gpu_ms.median,
        trace_ms: timing.trace_ms.median,
        non_trace_share: timing.non_trace_share(),
        rays_per_pixel: frame.stats.rays as f64 / pixels,
        samples_per_pixel: frame.stats.samples_traced as f64 / pixels,
        flip_mean,
        psnr,
        flip_over_0_1,
        missed_features: edges.map(|e| missed_features(&flip, e)),
        level_bytes: frame.stats.level_bytes,
        timing,
        within_reference_floor: false,
    })
}

/// Where a result came from: the device, its driver, the back-end and this build (the first
/// fields of results.json, summary.json and temporal.json).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Provenance {
    pub device: String,
    pub driver: String,
    pub vulkan_version: String,
    pub backend: String,
    pub backend_reason: String,
    pub version: String,
    pub git_revision: String,
}

impl Provenance {
    /// The renderer's device and back-end, and this build.
    pub fn of(r: &Renderer) -> Provenance {
        let dev = &r.gpu().info;
        Provenance {
            device: dev.name.clone(),
            driver: dev.driver.clone(),
            vulkan_version: dev.api_version.clone(),
            backend: r.backend.name().to_string(),
            backend_reason: r.backend_reason.name().to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: env!("TRISAMPLE_GIT_REV").to_string(),
        }
    }
}

/// Everything a bench run produced (results.json).
#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchReport {
    #[serde(flatten)]
    pub provenance: Provenance,
    pub scene: String,
    pub settings: BenchSettings,
    pub reference: ReferenceInfo,
    pub runs: Vec<RunResult>,
    /// Indices into `runs` of the Pareto front (frame time vs FLIP).
    pub pareto_front: Vec<usize>,
    /// Indices into `runs` of the Pareto front on rays per pixel vs FLIP.
    pub pareto_front_rays: Vec<usize>,
    /// The adaptive curves' rows (confirmed by renders, `confirm.rs`).
    pub equal_quality: Vec<quality::EqualQuality>,
    /// The reference's own error (also under `reference.floor`).
    pub reference_floor: ReferenceFloor,
    /// Every configuration's rows, fixed methods too (the suite's summary reads them).
    #[serde(skip)]
    pub all_quality: Vec<quality::EqualQuality>,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct ReferenceInfo {
    /// `sheared`: F×F samples a pixel on four sheared grids no method shares (reference/pattern.rs).
    pub method: String,
    pub ss: u32,
    pub cached: bool,
    pub render_ms: f64,
    pub floor: ReferenceFloor,
}

impl ReferenceInfo {
    pub fn of(rf: &reference::Reference, render_ms: f64) -> ReferenceInfo {
        ReferenceInfo {
            method: reference::PATTERN_NAME.into(),
            ss: rf.floor.ss,
            cached: rf.cached,
            render_ms,
            floor: rf.floor,
        }
    }
}

/// Runs the whole sweep and writes results.json, results.csv, tradeoff.{png,svg} and
/// tradeoff_psnr.{png,svg} into `b.out_dir`.
pub fn run_bench(r: &mut Renderer, b: &BenchSettings, progress: bool) -> Result<BenchReport> {
    let start = std::time::Instant::now();
    let rf = reference::reference(r, &b.frame, b.reference_ss, &b.cache_dir)?;
    let info = ReferenceInfo::of(&rf, start.elapsed().as_secs_f64() * 1e3);
    // The reference's edge pixels: where its reference-rate primary rays hit more than one
    // object or material.
    let (edges, _) = reference::edge_mask(r, &b.frame, b.reference_ss, &b.cache_dir)?;
    let mut measured = |b: &BenchSettings, spec: &RunSpec| {
        let mut run = measure(r, b, spec, &rf.image, Some(&edges))?;
        run.within_reference_floor = rf.floor.contains(run.flip_mean, run.psnr);
        anyhow::Ok(run)
    };
    let specs = b.specs();
    let bar = progress.then(|| progress_bar(specs.len()));
    let mut runs = Vec::with_capacity(specs.len());
    for spec in &specs {
        if let Some(bar) = &bar {
            bar.set_message(format!("{} τ={}", spec.label(), spec.threshold()));
        }
        runs.push(measured(b, spec)?);
        if let Some(bar) = &bar {
            bar.inc(1);
        }
    }
    if let Some(bar) = &bar {
        bar.set_message("confirming the equal-quality crossings");
    }
    // A bisection step: one frame after the bench's warm-up (hysteresis settles as in the sweep).
    let single = BenchSettings { frames: 1, ..b.clone() };
    let mut probe = |spec: &RunSpec, timed: bool| measured(if timed { b } else { &single }, spec);
    let all_quality = confirm::confirmed_rows(&runs, Some(&rf.floor), &mut probe)?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let equal_quality = quality::adaptive_rows(&runs, &all_quality);
    let report = BenchReport {
        provenance: Provenance::of(r),
        scene: r.scene().name.clone(),
        settings: b.clone(),
        reference_floor: rf.floor,
        reference: info,
        pareto_front: quality::pareto_front(&runs),
        pareto_front_rays: quality::pareto_front_rays(&runs),
        runs,
        equal_quality,
        all_quality,
    };
    write_outputs(b, &report)?;
    Ok(report)
}

fn progress_bar(len: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} [{elapsed}, eta {eta}]")
            .expect("progress template"),
    );
    bar
}

fn write_outputs(b: &BenchSettings, report: &BenchReport) -> Result<()> {
    use anyhow::Context as _;
    std::fs::create_dir_all(&b.out_dir).with_context(|| format!("creating {}", b.out_dir.display()))?;
    output::write(&b.out_dir.join("results.json"), &serde_json::to_string_pretty(report)?)?;
    let rows: Vec<csv::ResultsRow> = report.runs.iter().map(csv::ResultsRow::from).collect();
    output::write(&b.out_dir.join("results.csv"), &csv::write(&rows))?;
    let title = format!(
        "{} {}x{} on {} ({})",
        report.scene, b.frame.width, b.frame.height, report.provenance.device, report.provenance.backend
    );
    plot::write_plots(&b.out_dir, "tradeoff", &report.runs, quality::Metric::Flip, &title)?;
    plot::write_plots(&b.out_dir, "tradeoff_psnr", &report.runs, quality::Metric::Psnr, &title)
}
