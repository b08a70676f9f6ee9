//! The bench's CSV files: one row type per file, one writer. A row's fields are its columns, in
//! order (the header is their names); each cell is formatted once, here: integers and booleans
//! as they are, other numbers with six decimals, non-finite ones "inf", absent ones empty.
//! Every file leads with the columns it has always had and ends with the key columns it gained,
//! so the rows of one file never share a key (`SamplingSettings::key`).

use super::quality::{Criterion, EqualQuality};
use super::summary::SummaryMethod;
use super::temporal::{TemporalFrame, TemporalRun};
use super::RunResult;
use crate::sampling::SamplingSettings;
use serde::Serialize;

/// A number as a CSV cell: six decimals; any non-finite value is "inf".
pub fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6}")
    } else {
        "inf".to_string()
    }
}

/// An optional number: empty when absent.
pub fn opt_num(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

/// A CSV file of `rows`: a header of the row type's field names, then one line a row.
pub fn write<T: Serialize + Default>(rows: &[T]) -> String {
    let mut out = columns::<T>().join(",");
    out.push('\n');
    for row in rows {
        out.push_str(&cells(row).join(","));
        out.push('\n');
    }
    out
}

/// The columns of row type `T`, in order.
pub fn columns<T: Serialize + Default>() -> Vec<String> {
    match serde_json::to_value(T::default()) {
        Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
        _ => unreachable!("a CSV row type serializes as a struct of cells"),
    }
}

fn cells<T: Serialize>(row: &T) -> Vec<String> {
    match serde_json::to_value(row) {
        Ok(serde_json::Value::Object(m)) => {
            m.into_values().map(|v| v.as_str().unwrap_or_default().to_string()).collect()
        }
        _ => unreachable!("a CSV row type serializes as a struct of cells"),
    }
}

/// The six key columns every results file has always led with.
#[derive(Clone, Debug, Default, Serialize)]
pub struct KeyHead {
    pub method: String,
    pub rule: String,
    pub lattice: String,
    pub levels: String,
    pub ss: String,
    pub threshold: String,
}

/// The key columns the files gained, appended last (empty where the method has none).
#[derive(Clone, Debug, Default, Serialize)]
pub struct KeyTail {
    pub scale: String,
    pub upscaler: String,
    pub selective_samples: String,
    pub finest: String,
    pub metric: String,
    pub coverage: String,
}

/// The key of `s` as cells: the head and the tail.
pub fn key_cells(s: &SamplingSettings) -> (KeyHead, KeyTail) {
    let k = s.key();
    let head = KeyHead {
        method: k.method.to_string(),
        rule: k.rule.name().into(),
        lattice: k.lattice.name().into(),
        levels: k.levels.to_string(),
        ss: k.ss.to_string(),
        threshold: num(f64::from(k.threshold)),
    };
    let tail = KeyTail {
        scale: opt_num(k.scale.map(f64::from)),
        upscaler: k.upscaler.map(|u| u.name().to_string()).unwrap_or_default(),
        selective_samples: k.selective_samples.map(|n| n.to_string()).unwrap_or_default(),
        finest: k.finest.name().into(),
        metric: k.metric.name().into(),
        coverage: k.coverage.name().into(),
    };
    (head, tail)
}

/// results.csv: one row per run (the `runs` of results.json).
#[derive(Clone, Debug, Default, Serialize)]
pub struct ResultsRow {
    #[serde(flatten)]
    pub key: KeyHead,
    pub fps: String,
    pub frame_ms: String,
    pub gpu_ms: String,
    pub rays_per_pixel: String,
    pub samples_per_pixel: String,
    pub flip_mean: String,
    pub psnr: String,
    pub flip_over_0_1: String,
    /// Empty while results.json has it null.
    pub missed_features: String,
    pub within_reference_floor: String,
    #[serde(flatten)]
    pub key_tail: KeyTail,
    pub temporal: String,
}

impl From<&RunResult> for ResultsRow {
    fn from(r: &RunResult) -> Self {
        let (key, key_tail) = key_cells(&r.spec);
        ResultsRow {
            key,
            fps: num(r.fps),
            frame_ms: num(r.frame_ms),
            gpu_ms: num(r.gpu_ms),
            rays_per_pixel: num(r.rays_per_pixel),
            samples_per_pixel: num(r.samples_per_pixel),
            flip_mean: num(r.flip_mean),
            psnr: num(r.psnr),
            flip_over_0_1: num(r.flip_over_0_1),
            missed_features: opt_num(r.missed_features),
            within_reference_floor: r.within_reference_floor.to_string(),
            key_tail,
            temporal: r.spec.temporal.to_string(),
        }
    }
}

/// temporal.csv: one row per configuration over the path.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TemporalRow {
    #[serde(flatten)]
    pub key: KeyHead,
    pub frames: String,
    pub rays_per_frame: String,
    pub rays_per_pixel: String,
    pub samples_per_pixel: String,
    pub flip_mean: String,
    pub flip_worst: String,
    pub flip_worst_frame: String,
    pub psnr: String,
    pub psnr_worst: String,
    pub psnr_worst_frame: String,
    pub tpsnr: String,
    pub tpsnr_worst: String,
    pub ray_ratio_ssaa: String,
    pub flip_ratio_ssaa: String,
    pub tpsnr_minus_ssaa: String,
    pub ray_ratio_rgss: String,
    pub flip_ratio_rgss: String,
    pub tpsnr_minus_rgss: String,
    pub gpu_ms: String,
    pub temporal: String,
    #[serde(flatten)]
    pub key_tail: KeyTail,
}

impl From<&TemporalRun> for TemporalRow {
    fn from(r: &TemporalRun) -> Self {
        let (key, key_tail) = key_cells(&r.spec);
        TemporalRow {
            key,
            frames: r.frames.to_string(),
            rays_per_frame: num(r.rays_per_frame),
            rays_per_pixel: num(r.rays_per_pixel),
            samples_per_pixel: num(r.samples_per_pixel),
            flip_mean: num(r.flip_mean),
            flip_worst: num(r.flip_worst),
            flip_worst_frame: r.flip_worst_frame.to_string(),
            psnr: num(r.psnr),
            psnr_worst: num(r.psnr_worst),
            psnr_worst_frame: r.psnr_worst_frame.to_string(),
            tpsnr: opt_num(r.tpsnr),
            tpsnr_worst: opt_num(r.tpsnr_worst),
            ray_ratio_ssaa: opt_num(r.ray_ratio_ssaa),
            flip_ratio_ssaa: opt_num(r.flip_ratio_ssaa),
            tpsnr_minus_ssaa: opt_num(r.tpsnr_minus_ssaa),
            ray_ratio_rgss: opt_num(r.ray_ratio_rgss),
            flip_ratio_rgss: opt_num(r.flip_ratio_rgss),
            tpsnr_minus_rgss: opt_num(r.tpsnr_minus_rgss),
            gpu_ms: num(r.gpu_ms),
            temporal: r.spec.temporal.to_string(),
            key_tail,
        }
    }
}

/// temporal_frames.csv: one row per configuration and frame.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TemporalFrameRow {
    #[serde(flatten)]
    pub key: KeyHead,
    pub frame: String,
    pub rays: String,
    pub rays_per_pixel: String,
    pub samples_per_pixel: String,
    pub flip_mean: String,
    pub psnr: String,
    pub flip_over_0_1: String,
    pub tpsnr: String,
    pub gpu_ms: String,
    pub temporal: String,
    #[serde(flatten)]
    pub key_tail: KeyTail,
}

impl TemporalFrameRow {
    pub fn of(r: &TemporalRun, f: &TemporalFrame) -> Self {
        let (key, key_tail) = key_cells(&r.spec);
        TemporalFrameRow {
            key,
            frame: f.frame.to_string(),
            rays: f.rays.to_string(),
            rays_per_pixel: num(f.rays_per_pixel),
            samples_per_pixel: num(f.samples_per_pixel),
            flip_mean: num(f.flip_mean),
            psnr: num(f.psnr),
            flip_over_0_1: num(f.flip_over_0_1),
            tpsnr: opt_num(f.tpsnr),
            gpu_ms: num(f.gpu_ms),
            temporal: r.spec.temporal.to_string(),
            key_tail,
        }
    }

    /// Every frame of every run.
    pub fn all(runs: &[TemporalRun]) -> Vec<TemporalFrameRow> {
        runs.iter().flat_map(|r| r.per_frame.iter().map(move |f| TemporalFrameRow::of(r, f))).collect()
    }
}

/// summary.csv: one row per (scene, curve, baseline, metric, tolerance). The curve's label is
/// its configuration's name (`SamplingSettings::label`), unique within a scene.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SummaryRow {
    pub scene: String,
    pub curve: String,
    pub method: String,
    pub adaptive: String,
    pub pareto: String,
    pub pareto_rays: String,
    pub baseline: String,
    pub metric: String,
    pub tolerance: String,
    pub tolerance_unit: String,
    pub psnr_db_tolerance: String,
    pub met: String,
    pub threshold: String,
    pub at_sweep_end: String,
    pub fps_ratio: String,
    pub ray_ratio: String,
    pub rays_per_pixel: String,
    pub flip_mean: String,
    pub psnr: String,
    pub missed_features: String,
    pub confirmed: String,
    pub within_reference_floor: String,
    pub estimate_threshold: String,
    pub estimate_rays_per_pixel: String,
    pub decided_threshold: String,
    pub decided_ray_ratio: String,
}

/// The name summary.csv writes for a criterion.
pub fn criterion_name(c: Criterion) -> &'static str {
    match c {
        Criterion::Flip => "flip",
        Criterion::Psnr => "psnr",
        Criterion::Joint => "joint",
    }
}

impl SummaryRow {
    pub fn of(m: &SummaryMethod, e: &EqualQuality) -> Self {
        SummaryRow {
            scene: m.scene.clone(),
            curve: m.curve.clone(),
            method: m.method.name().into(),
            adaptive: m.adaptive.to_string(),
            pareto: m.pareto.to_string(),
            pareto_rays: m.pareto_rays.to_string(),
            baseline: e.baseline.clone(),
            metric: criterion_name(e.metric).into(),
            tolerance: num(e.tolerance),
            tolerance_unit: e.tolerance_unit.to_string(),
            psnr_db_tolerance: opt_num(e.psnr_db_tolerance),
            met: e.met.to_string(),
            threshold: opt_num(e.threshold),
            at_sweep_end: e.at_sweep_end.to_string(),
            fps_ratio: opt_num(e.speedup),
            ray_ratio: opt_num(e.ray_ratio),
            rays_per_pixel: opt_num(e.rays_per_pixel),
            flip_mean: opt_num(e.flip_mean),
            psnr: opt_num(e.psnr),
            missed_features: opt_num(e.missed_features),
            confirmed: e.confirmed.to_string(),
            within_reference_floor: e.within_reference_floor.to_string(),
            estimate_threshold: opt_num(e.estimate.and_then(|x| x.threshold)),
            estimate_rays_per_pixel: opt_num(e.estimate.map(|x| x.rays_per_pixel)),
            decided_threshold: opt_num(e.decided.and_then(|x| x.threshold)),
            decided_ray_ratio: opt_num(e.decided.map(|x| x.ray_ratio)),
        }
    }

    /// Every comparison of every curve.
    pub fn all(methods: &[SummaryMethod]) -> Vec<SummaryRow> {
        methods.iter().flat_map(|m| m.equal_quality.iter().map(move |e| SummaryRow::of(m, e))).collect()
    }
}
