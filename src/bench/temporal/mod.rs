//! `trisample bench --path P --path-frames N`: the bench in motion. For each configuration of the
//! sweep (classic, ssaa S, rgss, quad/tri over rules × L × τ) render the N frames of the camera
//! path (two in flight, every frame's image read back), compare each frame with that pose's SSAA
//! reference (cached per pose like a still bench's), and report per-frame FLIP and PSNR (mean and
//! worst frame), tPSNR (flicker: `metrics::temporal`) and rays per frame; write temporal.json,
//! temporal.csv (one row per configuration) and temporal_frames.csv (one row per configuration
//! and frame), and with `gif` animated GIFs of every sequence and of its FLIP maps.
//!
//! No warm-up frames are rendered (frame 0 of the first configuration includes shader
//! compilation): times are medians over the path and secondary here; rays are the figure.

mod churn;
mod gif;
mod schema;
mod sequence;

pub use churn::decision_churn;
pub use gif::write_gif;
pub use schema::{DecisionChurn, Pose, TemporalFrame, TemporalReference, TemporalReport, TemporalRun};
pub use sequence::{measure_sequence, references, render_sequence, PathReferences, Sequence};

use super::output;
use super::reference::ReferenceFloor;
use super::{csv, BenchSettings};
use crate::image_io::Rgba8Image;
use crate::render::{RenderSettings, Renderer};
use crate::sampling::names::threshold_name;
use crate::sampling::Method;
use crate::scene::path::CameraPath;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What the temporal bench runs.
#[derive(Clone, Debug)]
pub struct TemporalSettings {
    /// The sweep (frame settings, thresholds, levels, rules, lattice, reference, folders);
    /// `frames` and `warmup` (timed frames of a still bench) are not used.
    pub bench: BenchSettings,
    /// `still`, `orbit`, `dolly` or the path file.
    pub path: String,
    pub path_frames: usize,
    pub gif: bool,
    /// Also capture every frame of the adaptive runs and measure how their decision changes
    /// from frame to frame ([`DecisionChurn`]).
    pub decision_churn: bool,
}

/// `settings` of temporal.json.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TemporalSettingsJson {
    pub frame: RenderSettings,
    pub path: String,
    pub path_frames: usize,
    pub reference_ss: u32,
    #[serde(serialize_with = "output::f32s_finite_or_string")]
    pub thresholds: Vec<f32>,
    pub levels: Vec<u32>,
    /// `--levels` held auto (each finest pattern also ran at auto's L for its S).
    pub levels_auto: bool,
    pub rules: Vec<crate::sampling::Rule>,
    pub lattice: crate::sampling::Lattice,
    pub out_dir: PathBuf,
    pub cache_dir: PathBuf,
    pub gif: bool,
    pub decision_churn: bool,
}

impl TemporalSettings {
    pub fn json(&self) -> TemporalSettingsJson {
        let b = &self.bench;
        TemporalSettingsJson {
            frame: b.frame.clone(),
            path: self.path.clone(),
            path_frames: self.path_frames,
            reference_ss: b.reference_ss,
            thresholds: b.thresholds.clone(),
            levels: b.levels.clone(),
            levels_auto: b.levels_auto,
            rules: b.rules.clone(),
            lattice: b.lattice,
            out_dir: b.out_dir.clone(),
            cache_dir: b.cache_dir.clone(),
            gif: self.gif,
            decision_churn: self.decision_churn,
        }
    }
}

/// Runs the temporal bench and writes its files into `t.bench.out_dir`.
pub fn run_temporal(
    r: &mut Renderer,
    t: &TemporalSettings,
    path: &CameraPath,
    progress: bool,
) -> Result<TemporalReport> {
    let b = &t.bench;
    let start_camera = r.scene().camera.clone();
    let poses = path.poses(t.path_frames)?;
    if progress {
        eprintln!("references: {} frames of {}x{} samples a pixel", poses.len(), b.reference_ss, b.reference_ss);
    }
    let path_refs = PathReferences::of(r, b, &poses)?;
    let (refs, floor) = (&path_refs.images, path_refs.floor);
    let specs = b.specs();
    let gif_dir = b.out_dir.join("gif");
    let mut files = Vec::new();
    if t.gif {
        std::fs::create_dir_all(&gif_dir).with_context(|| format!("creating {}", gif_dir.display()))?;
        write_gif(&gif_dir.join("reference.gif"), refs)?;
        files.push("gif/reference.gif".to_string());
    }
    let mut runs = Vec::with_capacity(specs.len());
    let mut ssaa_images: Option<Vec<Rgba8Image>> = None;
    for (i, spec) in specs.iter().enumerate() {
        if progress {
            eprintln!("[{}/{}] {} τ={}", i + 1, specs.len(), spec.label(), spec.threshold());
        }
        let s = RenderSettings { sampling: spec.0.clone(), ..b.frame.clone() };
        let seq = render_sequence(r, &s, &poses)?;
        let (mut run, maps) = measure_sequence(spec, &seq, refs, t.gif)?;
        run.within_reference_floor = floor.contains(run.flip_mean, run.psnr);
        if t.decision_churn && spec.method().is_adaptive() && !spec.temporal {
            run.decision_churn = Some(decision_churn(r, &s, &poses, &seq, refs, ssaa_images.as_deref())?);
        }
        if t.gif {
            let slug = spec.slug();
            write_gif(&gif_dir.join(format!("{slug}.gif")), &seq.images)?;
            write_gif(&gif_dir.join(format!("{slug}-flip.gif")), &maps)?;
            files.push(format!("gif/{slug}.gif"));
            files.push(format!("gif/{slug}-flip.gif"));
        }
        if t.decision_churn && spec.method() == Method::Ssaa && ssaa_images.is_none() {
            ssaa_images = Some(seq.images);
        }
        runs.push(run);
    }
    r.set_camera(start_camera);
    compare_with_baselines(&mut runs, &floor);
    files.splice(0..0, ["temporal.csv".to_string(), "temporal_frames.csv".to_string()]);
    let report = TemporalReport {
        provenance: super::Provenance::of(r),
        scene: r.scene().name.clone(),
        settings: t.json(),
        poses: poses.iter().enumerate().map(|(k, c)| Pose::of(k, c)).collect(),
        reference: TemporalReference {
            method: super::reference::PATTERN_NAME.into(),
            ss: b.reference_ss,
            cached_frames: path_refs.cached,
            rendered_frames: poses.len() - path_refs.cached,
            render_ms: path_refs.render_ms,
            floors: path_refs.floors.clone(),
        },
        reference_floor: floor,
        runs,
        files,
    };
    write_outputs(&b.out_dir, &report)?;
    Ok(report)
}

/// Fills the ratios against ssaa (the first ssaa run) and rgss, and marks FLIP comparisons whose
/// gap is within the references' floor.
fn compare_with_baselines(runs: &mut [TemporalRun], floor: &ReferenceFloor) {
    let find = |m: Method| runs.iter().find(|r| r.spec.method() == m).map(|r| (r.rays_per_frame, r.flip_mean, r.tpsnr));
    let (ssaa, rgss) = (find(Method::Ssaa), find(Method::Rgss));
    let delta = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() => Some(a - b),
        _ => None,
    };
    for r in runs.iter_mut() {
        if let Some((rays, flip, tpsnr)) = ssaa {
            r.ray_ratio_ssaa = Some(r.rays_per_frame / rays);
            r.flip_ratio_ssaa = Some(r.flip_mean / flip);
            r.tpsnr_minus_ssaa = delta(r.tpsnr, tpsnr);
            r.flip_vs_ssaa_within_reference_floor = Some(!floor.separates_flip(r.flip_mean, flip));
        }
        if let Some((rays, flip, tpsnr)) = rgss {
            r.ray_ratio_rgss = Some(r.rays_per_frame / rays);
            r.flip_ratio_rgss = Some(r.flip_mean / flip);
            r.tpsnr_minus_rgss = delta(r.tpsnr, tpsnr);
            r.flip_vs_rgss_within_reference_floor = Some(!floor.separates_flip(r.flip_mean, flip));
        }
    }
}

/// The printed table: one line per configuration.
pub fn table(runs: &[TemporalRun]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<22} {:>7} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>9} {:>9}",
        "method", "τ", "rays/px", "FLIP", "worst", "PSNR", "worst", "tPSNR", "rays/ssaa", "FLIP/ssaa"
    );
    let db = |v: f64| if v.is_finite() { format!("{v:.2}") } else { "inf".into() };
    for r in runs {
        let tau = if r.spec.method().is_adaptive() { threshold_name(r.spec.threshold()) } else { "-".into() };
        let _ = writeln!(
            out,
            "{:<22} {:>7} {:>8.3} {:>8.4} {:>8.4} {:>7} {:>7} {:>7} {:>9} {:>9}{}",
            r.label,
            tau,
            r.rays_per_pixel,
            r.flip_mean,
            r.flip_worst,
            db(r.psnr),
            db(r.psnr_worst),
            r.tpsnr.map(db).unwrap_or_else(|| "-".into()),
            r.ray_ratio_ssaa.map_or("-".into(), |v| format!("{:.0}%", 100.0 * v)),
            r.flip_ratio_ssaa.map_or("-".into(), |v| format!("{v:.2}")),
            if r.flip_vs_ssaa_within_reference_floor == Some(true) { " ≈floor" } else { "" }
        );
    }
    out
}

fn write_outputs(dir: &Path, report: &TemporalReport) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut json = serde_json::to_string_pretty(report)?;
    json.push('\n');
    output::write(&dir.join("temporal.json"), &json)?;
    let rows: Vec<csv::TemporalRow> = report.runs.iter().map(csv::TemporalRow::from).collect();
    output::write(&dir.join("temporal.csv"), &csv::write(&rows))?;
    output::write(&dir.join("temporal_frames.csv"), &csv::write(&csv::TemporalFrameRow::all(&report.runs)))
}
