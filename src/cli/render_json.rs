//! `render --json`: the frame's record as a type, so a field cannot be renamed without the
//! compiler seeing it (field names are a contract: docs/OUTPUT.md "render --json").

use crate::accel::AccelStats;
use crate::bench::budget::Choice;
use crate::bench::temporal::Pose;
use crate::render::{Frame, FrameStats, LevelStats, PassTime, RenderSettings, Renderer};
use crate::sampling::{Coverage, Finest, Lattice, Metric, Rule, SamplingParams, TraceMode};
use crate::scene::{Lighting, ShadingFeatures};
use serde::Serialize;
use std::path::PathBuf;

/// One rendered frame: device, settings, counters, timings.
#[derive(Serialize)]
pub struct FrameRecord {
    pub device: String,
    pub driver: String,
    pub backend: &'static str,
    /// Why that back-end (`BackendReason::name`).
    pub backend_reason: &'static str,
    pub width: u32,
    pub height: u32,
    pub rays: u64,
    pub samples_traced: u64,
    pub frame_ms: f64,
    pub passes: Vec<PassTime>,
    pub method: &'static str,
    /// τ: a number, or "inf" (JSON has no infinity).
    #[serde(serialize_with = "crate::sampling::names::threshold_json")]
    pub threshold: f32,
    pub rule: Rule,
    pub lattice: Lattice,
    pub finest: Option<Finest>,
    pub metric: Metric,
    pub temporal: bool,
    pub hysteresis: f32,
    pub coverage: Coverage,
    pub trace_mode: TraceMode,
    pub ss: u32,
    pub level_bytes: u64,
    pub levels: Vec<LevelStats>,
    pub bounces: u32,
    pub light_samples: u32,
    pub accel: AccelStats,
    pub features: ShadingFeatures,
    pub validation_messages: u64,
    pub version: &'static str,
    /// What the file brought that was ignored, the lighting and the exposure.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ignored: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lighting: Option<Lighting>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exposure: Option<ExposureRecord>,
    /// Budget mode: the choice and its calibration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<Choice>,
    /// `--path`: the path and every frame of it (the fields above are the last frame's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<PathRecord>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames: Option<Vec<PathFrameRecord>>,
}

/// What the loaded scene brought: what was ignored, the lighting, the exposure.
pub struct LoadedJson {
    pub ignored: Vec<String>,
    pub lighting: Lighting,
    pub exposure: ExposureRecord,
}

/// The exposure the frames used and how it was found.
#[derive(Serialize)]
pub struct ExposureRecord {
    pub value: f32,
    /// Metered (no `--exposure`).
    pub auto: bool,
    pub metered_lux: f64,
    pub rig_lux: f64,
}

#[derive(Serialize)]
pub struct PathRecord {
    pub name: String,
    pub frames: usize,
}

/// One frame of a path.
#[derive(Serialize)]
pub struct PathFrameRecord {
    pub frame: usize,
    pub out: PathBuf,
    pub camera: CameraRecord,
    pub rays: u64,
    pub samples_traced: u64,
    pub frame_ms: f64,
    pub gpu_ms: f64,
    pub passes: Vec<PassTime>,
    pub levels: Vec<LevelStats>,
}

#[derive(Serialize)]
pub struct CameraRecord {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    pub fov_y_deg: f32,
}

impl PathFrameRecord {
    pub fn of(frame: usize, out: PathBuf, pose: &Pose, st: &FrameStats) -> PathFrameRecord {
        PathFrameRecord {
            frame,
            out,
            camera: CameraRecord { eye: pose.eye, target: pose.target, up: pose.up, fov_y_deg: pose.fov_y_deg },
            rays: st.rays,
            samples_traced: st.samples_traced,
            frame_ms: st.frame_ms,
            gpu_ms: st.gpu_ms(),
            passes: st.passes.clone(),
            levels: st.levels.clone(),
        }
    }
}

impl FrameRecord {
    /// With what the loaded scene brought.
    pub fn with_loaded(self, l: LoadedJson) -> FrameRecord {
        FrameRecord { ignored: Some(l.ignored), lighting: Some(l.lighting), exposure: Some(l.exposure), ..self }
    }

    /// The record of frame `f` rendered by `r` with `s` (the optional parts unset).
    pub fn of(r: &Renderer, s: &RenderSettings, f: &Frame, validation_messages: u64) -> FrameRecord {
        let p = SamplingParams::from(&s.sampling);
        FrameRecord {
            device: r.gpu().info.name.clone(),
            driver: r.gpu().info.driver.clone(),
            backend: r.backend.name(),
            backend_reason: r.backend_reason.name(),
            width: s.width,
            height: s.height,
            rays: f.stats.rays,
            samples_traced: f.stats.samples_traced,
            frame_ms: f.stats.frame_ms,
            passes: f.stats.passes.clone(),
            method: s.sampling.method().name(),
            threshold: p.threshold,
            rule: p.rule,
            lattice: p.lattice,
            finest: Some(p.finest()),
            metric: s.sampling.metric(),
            temporal: p.temporal,
            hysteresis: p.hysteresis,
            coverage: p.coverage(),
            trace_mode: p.trace_mode,
            ss: s.sampling.effective_ss(),
            level_bytes: f.stats.level_bytes,
            levels: f.stats.levels.clone(),
            bounces: s.bounces,
            light_samples: s.light_samples,
            accel: r.accel_stats.clone(),
            features: r.features,
            validation_messages,
            version: env!("CARGO_PKG_VERSION"),
            ignored: None,
            lighting: None,
            exposure: None,
            budget: None,
            path: None,
            frames: None,
        }
    }
}
