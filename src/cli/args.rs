//! Flag groups shared by several commands (flattened into each command's arguments), so a flag
//! means the same everywhere.

use crate::gpu::{DeviceSelector, GpuDesc};
use crate::render::{BackendChoice, RenderSettings};
use crate::sampling::{Lattice, Method, Rule, SamplingSettings, TraceMode};
use clap::Args;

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
    #[arg(long, value_enum, default_value = "auto")]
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
    /// Linear exposure before the ACES tone curve. `render` without it meters the scene's
    /// lights (auto exposure, README "Exposure"); the other commands use 1.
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
    #[arg(long, value_enum, default_value = "classic")]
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
    #[arg(long, value_enum, default_value = "support")]
    pub rule: Rule,
    /// Pixel-centred levels, or nested ones whose coarse rays are reused.
    #[arg(long, value_enum, default_value = "nested")]
    pub lattice: Lattice,
    /// How refined levels find the samples to trace (compacted list + indirect dispatch, or a
    /// thread per sample checking its flag).
    #[arg(long, value_enum, default_value = "list")]
    pub trace_mode: TraceMode,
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
