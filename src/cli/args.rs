//! Flag groups shared by several commands (flattened into each command's arguments), so a flag
//! means the same everywhere.

use crate::gpu::{DeviceSelector, GpuDesc};
use crate::render::{BackendChoice, RenderSettings, View};
use crate::sampling::SamplingSettings;
use clap::Args;

pub use crate::sampling::params::named;
/// How a frame is sampled: every flag of every method, checked and typed by `settings()`.
pub use crate::sampling::SamplingParams as SamplingArgs;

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
            view: View::Image,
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
