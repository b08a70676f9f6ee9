//! Flag groups shared by several commands (flattened into each command's arguments), so a flag
//! means the same everywhere.

use crate::gpu::{DeviceSelector, GpuDesc};
use crate::render::{BackendChoice, RenderSettings};
use crate::sampling::{Coverage, Finest, Lattice, Method, Metric, Rule, SamplingSettings, TraceMode, Upscaler};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::Args;

/// A clap parser for one of trisample's enums, from its list of values and their names: the
/// spelling on the command line is each enum's `name()`, and the enums themselves know nothing
/// of clap.
pub fn named<T: Copy + Send + Sync + 'static>(
    all: &'static [T],
    name: fn(T) -> &'static str,
) -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(all.iter().map(|&v| name(v)))
        .map(move |s: String| *all.iter().find(|&&v| name(v) == s).expect("clap accepted only listed names"))
}

#[derive(Args, Debug, Clone)]
pub struct GpuArgs {
    /// GPU to use: an index from `trisample info`, or part of its name.
    #[arg(long, default_value = "auto")]
    pub device: DeviceSelector,
    /// Enable VK_LAYER_KHRONOS_validation (with synchronization validation); messages go to the
    /// log, and the command fails if there are any.
    #[arg(long)]
    pub validate: bool,
    /// Print one JSON object on stdout (logs go to stderr).
    #[arg(long)]
    pub json: bool,
}

impl GpuArgs {
    pub fn desc(&self) -> GpuDesc {
        GpuDesc { device: self.device.clone(), validate: self.validate, want_ray_query: true, ..Default::default() }
    }
}

/// What every frame needs besides its sampling.
#[derive(Args, Debug, Clone)]
pub struct FrameArgs {
    /// Trace back-end.
    #[arg(long, value_parser = named(&BackendChoice::ALL, BackendChoice::name), default_value = "auto")]
    pub backend: BackendChoice,
    #[arg(long, default_value_t = 512)]
    pub width: u32,
    #[arg(long, default_value_t = 512)]
    pub height: u32,
    /// Specular bounces after the primary hit (reflection / refraction).
    #[arg(long, default_value_t = 4)]
    pub bounces: u32,
    /// Shadow rays per diffuse hit, on a fixed stratified pattern.
    #[arg(long, default_value_t = 8)]
    pub light_samples: u32,
    /// Linear exposure before the ACES tone curve. Without it `render`, `bench` and `view` meter
    /// the scene's lights (auto exposure, README "Exposure"; the built-in suite scenes keep 1);
    /// `perf` uses 1.
    #[arg(long)]
    pub exposure: Option<f32>,
}

impl FrameArgs {
    pub fn settings(&self, sampling: SamplingSettings) -> RenderSettings {
        RenderSettings {
            width: self.width,
            height: self.height,
            bounces: self.bounces,
            light_samples: self.light_samples,
            exposure: self.exposure.unwrap_or(1.0),
            sampling,
        }
    }
}

/// How a frame is sampled.
#[derive(Args, Debug, Clone)]
pub struct SamplingArgs {
    /// Sampling method.
    #[arg(long, value_parser = named(&Method::ALL, Method::name), default_value = "classic")]
    pub method: Method,
    /// Supersampling factor S (power of two): the finest level has (W·S)×(H·S) samples.
    #[arg(long, default_value_t = 2)]
    pub ss: u32,
    /// L: levels of quad / tri (level 0 traced in full; the coarsest grid may be 1x1).
    #[arg(long, default_value_t = 3)]
    pub levels: u32,
    /// τ: refine where the contrast d >= τ (0 traces everything, inf nothing after level 0).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub threshold: f32,
    /// Which coarse samples decide whether a fine sample is traced.
    #[arg(long, value_parser = named(&Rule::ALL, Rule::name), default_value = "support")]
    pub rule: Rule,
    /// Pixel-centred levels, or nested ones whose coarse rays are reused.
    #[arg(long, value_parser = named(&Lattice::ALL, Lattice::name), default_value = "nested")]
    pub lattice: Lattice,
    /// How refined levels find the samples to trace (compacted list + indirect dispatch, or a
    /// thread per sample checking its flag).
    #[arg(long, value_parser = named(&TraceMode::ALL, TraceMode::name), default_value = "list")]
    pub trace_mode: TraceMode,
    /// Finest-level samples held in memory at once (the finest level is refined, traced and
    /// resolved in strips of whole screen rows); 0: one screen's worth, W·H.
    #[arg(long, default_value_t = 0)]
    pub strip_samples: u64,
    /// upscale: screen pixels per traced pixel along each axis (1 to 8; 1 is classic).
    #[arg(long, default_value_t = 2.0)]
    pub scale: f32,
    /// upscale: bilinear, or edge (EASU edge-adaptive upsampling + RCAS sharpening).
    #[arg(long, value_parser = named(&Upscaler::ALL, Upscaler::name), default_value = "edge")]
    pub upscaler: Upscaler,
    /// upscale --upscaler edge: RCAS sharpening in stops, 0 (sharpest) to 2.
    #[arg(long, default_value_t = 0.25)]
    pub sharpness: f32,
    /// selective: supersamples of each flagged pixel (4: rotated grid; 8 or 16: N-rooks).
    #[arg(long, default_value_t = 8)]
    pub selective_samples: u32,
    /// selective: supersample the pixels whose contrast over their 8 neighbours is at least this
    /// (0 all, inf none).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub mask_threshold: f32,
    /// quad: the finest level's pattern, the square lattice or the rotated grid (rgss; --ss 2).
    /// Default: rgss for quad at --ss 2 (measured best), lattice otherwise.
    #[arg(long, value_parser = named(&Finest::ALL, Finest::name))]
    pub finest: Option<Finest>,
    /// quad, tri: what decides refinement — colour contrast, geometric edges (object, normal,
    /// depth), or both.
    #[arg(long, value_parser = named(&Metric::ALL, Metric::name), default_value = "colour")]
    pub metric: Metric,
    /// quad, tri: coverage for thin features — off, or thin (after each decision, every projected
    /// triangle narrower than the level's spacing flags the samples within one spacing of it).
    #[arg(long, value_parser = named(&Coverage::ALL, Coverage::name), default_value = "off")]
    pub coverage: Coverage,
    /// Reuse across frames: jittered lattices, the previous frames reprojected by each pixel's
    /// first-hit depth and blended in where they saw the same surface (classic, ssaa, rgss, quad,
    /// tri).
    #[arg(long)]
    pub temporal: bool,
    /// quad, tri: a temporally stable decision — a sample near one flagged on the frame before
    /// stays flagged down to this share of τ (0: off; below 1).
    #[arg(long, default_value_t = 0.0)]
    pub hysteresis: f32,
}

impl SamplingArgs {
    pub fn settings(&self) -> SamplingSettings {
        SamplingSettings {
            method: self.method,
            ss: self.ss,
            levels: self.levels,
            threshold: self.threshold,
            rule: self.rule,
            lattice: self.lattice,
            trace_mode: self.trace_mode,
            offset: [0.0, 0.0],
            strip_samples: self.strip_samples,
            scale: self.scale,
            upscaler: self.upscaler,
            sharpness: self.sharpness,
            selective_samples: self.selective_samples,
            mask_threshold: self.mask_threshold,
            finest: self.finest.unwrap_or_else(|| Finest::default_for(self.method, self.ss)),
            metric: self.metric,
            coverage: self.coverage,
            temporal: self.temporal,
            hysteresis: self.hysteresis,
        }
    }
}

/// How many frames a measurement times.
#[derive(Args, Debug, Clone)]
pub struct TimingArgs {
    /// Timed frames per configuration (after the warm-up).
    #[arg(long, default_value_t = 10)]
    pub frames: usize,
    /// Untimed frames first (shader compilation, caches).
    #[arg(long, default_value_t = 2)]
    pub warmup: usize,
}

impl TimingArgs {
    pub fn validate(&self) -> anyhow::Result<()> {
        if self.frames == 0 {
            anyhow::bail!("--frames 0: at least one timed frame is needed");
        }
        Ok(())
    }
}

/// Frames of a camera path when `--path-frames` is not given (`render`, `bench`; `view` plays
/// orbit and dolly for one period and a path file over 120 frames).
pub const DEFAULT_PATH_FRAMES: usize = 16;

/// A camera path over a sequence of frames (`render`, `bench`, `view`).
#[derive(Args, Debug, Clone, Default)]
pub struct PathArgs {
    /// Camera path: still, orbit (0.5° a frame about the up axis, back and forth within ±15°),
    /// dolly (1 % of the distance a frame towards the target, up to 30 % and back), or a file of
    /// keyed poses ("time eye_x eye_y eye_z target_x target_y target_z [up_x up_y up_z] [fov]" a
    /// line, interpolated linearly).
    #[arg(long)]
    pub path: Option<String>,
    /// Frames of the camera path (default 16; view: one period of orbit/dolly, 120 for a file).
    /// Not `--frames`, which already means timed frames (bench) or quit-after (view).
    #[arg(long, requires = "path")]
    pub path_frames: Option<usize>,
}

impl PathArgs {
    /// The path from the scene's camera, and its frame count (`default` when not given).
    pub fn camera_path(
        &self,
        camera: &crate::scene::Camera,
        default: impl FnOnce(&crate::scene::path::CameraPath) -> usize,
    ) -> anyhow::Result<Option<(crate::scene::path::CameraPath, usize)>> {
        let Some(spec) = &self.path else { return Ok(None) };
        let path = crate::scene::path::CameraPath::parse(spec, camera)?;
        let frames = match self.path_frames {
            Some(0) => anyhow::bail!("--path-frames 0: a path needs at least one frame"),
            Some(n) => n,
            None => default(&path),
        };
        Ok(Some((path, frames)))
    }
}
