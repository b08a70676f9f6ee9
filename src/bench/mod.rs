//! `trisample bench`: the speed/accuracy trade, measured. For each configuration (classic, ssaa,
//! rgss, and the adaptive methods over a τ sweep) time N frames after warm-up and compare the
//! image with a high-factor SSAA reference (FLIP, PSNR); write a table, results.json,
//! results.csv and the trade-off plots.

pub mod budget;
pub mod confirm;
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
use crate::sampling::{Coverage, Finest, Lattice, Method, Metric, Rule, SamplingSettings, Upscaler};
use anyhow::Result;
use reference::ReferenceFloor;
use std::path::PathBuf;
use timing::{time_frames, Timing};

/// One configuration of the sweep.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RunSpec {
    pub method: Method,
    pub rule: Rule,
    pub lattice: Lattice,
    pub levels: u32,
    pub ss: u32,
    /// τ for quad and tri; the mask threshold for selective.
    #[serde(serialize_with = "output::f32_finite_or_string")]
    pub threshold: f32,
    /// upscale: the factor and the upscaler (null otherwise).
    pub scale: Option<f32>,
    pub upscaler: Option<Upscaler>,
    /// selective: supersamples a flagged pixel (null otherwise).
    pub selective_samples: Option<u32>,
    /// quad: the finest level's pattern ("lattice" for every other method).
    pub finest: Finest,
    /// quad and tri: what the decision reads ("colour" for every other method).
    pub metric: Metric,
    /// Reuse across frames (`--temporal`, the temporal bench only): history blended in.
    pub temporal: bool,
    /// quad and tri: coverage for thin features ("off" for every other method).
    pub coverage: Coverage,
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
    #[serde(serialize_with = "output::f32s_finite_or_string")]
    pub thresholds: Vec<f32>,
    pub levels: Vec<u32>,
    pub rules: Vec<Rule>,
    pub lattice: Lattice,
    /// quad's finest patterns to sweep.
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
    /// adaptive method × rule × L over τ.
    pub fn specs(&self) -> Vec<RunSpec> {
        let ss = self.frame.sampling.ss;
        let base = |method, ss| RunSpec {
            method,
            rule: Rule::Support,
            lattice: self.lattice,
            levels: 1,
            ss,
            threshold: 0.0,
            scale: None,
            upscaler: None,
            selective_samples: None,
            finest: Finest::Lattice,
            metric: Metric::Colour,
            temporal: false,
            coverage: Coverage::Off,
        };
        let mut specs = vec![base(Method::Classic, 1), base(Method::Ssaa, ss), base(Method::Rgss, 2)];
        let b = &self.baselines;
        if b.fxaa {
            specs.push(base(Method::Fxaa, 1));
        }
        for &scale in &b.scales {
            for upscaler in [Upscaler::Bilinear, Upscaler::Edge] {
                specs.push(RunSpec { scale: Some(scale), upscaler: Some(upscaler), ..base(Method::Upscale, 1) });
            }
        }
        if b.checkerboard {
            specs.push(base(Method::Checkerboard, 1));
        }
        for &threshold in &b.mask_thresholds {
            let n = Some(b.selective_samples);
            specs.push(RunSpec { threshold, selective_samples: n, ..base(Method::Selective, 1) });
        }
        let rgss = ss == 2 && self.finests.contains(&Finest::Rgss);
        let adaptive = [(Method::Quad, Finest::Lattice), (Method::Quad, Finest::Rgss), (Method::Tri, Finest::Lattice)];
        for (method, finest) in adaptive {
            let wanted = match finest {
                Finest::Lattice => method == Method::Tri || self.finests.contains(&Finest::Lattice),
                Finest::Rgss => rgss,
            };
            if !wanted {
                continue;
            }
            for &coverage in &self.coverages {
                for &metric in &self.metrics {
                    for &rule in &self.rules {
                        for &levels in &self.levels {
                            for &threshold in &self.thresholds {
                                let spec = RunSpec {
                                    method,
                                    rule,
                                    levels,
                                    ss,
                                    threshold,
                                    finest,
                                    metric,
                                    coverage,
                                    ..base(method, ss)
                                };
                                specs.push(spec);
                            }
                        }
                    }
                }
            }
        }
        if self.frame.sampling.temporal {
            specs = with_temporal_twins(specs);
        }
        specs
    }
}

/// Each configuration that can reuse history followed by its temporal twin (`bench --path
/// --temporal`): the same rays with and without history, side by side.
fn with_temporal_twins(specs: Vec<RunSpec>) -> Vec<RunSpec> {
    let mut out = Vec::with_capacity(specs.len() * 2);
    for spec in specs {
        let twin = spec.method.supports_temporal().then(|| RunSpec { temporal: true, ..spec.clone() });
        out.push(spec);
        out.extend(twin);
    }
    out
}

impl RunSpec {
    pub fn sampling(&self, base: &SamplingSettings) -> SamplingSettings {
        SamplingSettings {
            method: self.method,
            ss: self.ss,
            levels: self.levels,
            threshold: self.threshold,
            rule: self.rule,
            lattice: self.lattice,
            scale: self.scale.unwrap_or(base.scale),
            upscaler: self.upscaler.unwrap_or(base.upscaler),
            selective_samples: self.selective_samples.unwrap_or(base.selective_samples),
            mask_threshold: if self.method == Method::Selective { self.threshold } else { base.mask_threshold },
            finest: self.finest,
            metric: self.metric,
            temporal: self.temporal,
            coverage: self.coverage,
            ..base.clone()
        }
    }

    pub fn label(&self) -> String {
        let label = self.label_still();
        if self.temporal {
            format!("{label} temporal")
        } else {
            label
        }
    }

    fn label_still(&self) -> String {
        match self.method {
            Method::Quad | Method::Tri => {
                let finest = if self.finest == Finest::Rgss { " rgss" } else { "" };
                let metric = match self.metric {
                    Metric::Colour => "",
                    Metric::Geometry => " geometry",
                    Metric::Both => " both",
                };
                let coverage = if self.coverage == Coverage::Thin { " cover" } else { "" };
                format!("{}{finest}{metric}{coverage} {} L={}", self.method.name(), self.rule_name(), self.levels)
            }
            Method::Ssaa => format!("ssaa S={}", self.ss),
            Method::Upscale => format!(
                "upscale {} x{}",
                self.upscaler.map_or("edge", Upscaler::name),
                self.scale.map_or_else(|| "2".to_string(), |s| format!("{s}"))
            ),
            Method::Selective => format!("selective N={}", self.selective_samples.unwrap_or(8)),
            m => m.name().to_string(),
        }
    }

    fn rule_name(&self) -> &'static str {
        match self.rule {
            Rule::Parent => "parent",
            Rule::Support => "support",
        }
    }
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
    let s = RenderSettings { sampling: spec.sampling(&b.frame.sampling), ..b.frame.clone() };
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

/// Everything a bench run produced (results.json).
#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchReport {
    pub device: String,
    pub driver: String,
    pub vulkan_version: String,
    pub backend: String,
    pub version: String,
    pub git_revision: String,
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
            bar.set_message(format!("{} τ={}", spec.label(), spec.threshold));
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
    let dev = &r.gpu().info;
    let report = BenchReport {
        device: dev.name.clone(),
        driver: dev.driver.clone(),
        vulkan_version: dev.api_version.clone(),
        backend: r.backend.name().to_string(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        git_revision: env!("TRISAMPLE_GIT_REV").to_string(),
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
    output::write(&b.out_dir.join("results.csv"), &output::csv(&report.runs))?;
    let title =
        format!("{} {}x{} on {} ({})", report.scene, b.frame.width, b.frame.height, report.device, report.backend);
    plot::write_plots(&b.out_dir, "tradeoff", &report.runs, quality::Metric::Flip, &title)?;
    plot::write_plots(&b.out_dir, "tradeoff_psnr", &report.runs, quality::Metric::Psnr, &title)
}
