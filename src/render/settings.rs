//! A frame's settings and the back-end choice, checked before any GPU work.

use crate::gpu::Gpu;
use crate::sampling::SamplingSettings;
use crate::setting::{Setting, SettingError};
use crate::shaders::Backend;
use anyhow::{bail, Result};

/// Which trace back-end to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackendChoice {
    /// Hardware ray queries on a GPU that has them; the compute BVH on a CPU implementation
    /// (lavapipe) and on devices without VK_KHR_ray_query (see `BackendReason`).
    #[default]
    Auto,
    RayQuery,
    Bvh,
}

/// Why a frame traces with the back-end it does: `info` prints it and every JSON carries it
/// as `backend_reason`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendReason {
    /// `--backend rayquery` or `--backend bvh`.
    Requested,
    /// `auto` on a GPU with ray queries.
    HardwareRayQuery,
    /// `auto` on a CPU implementation: its ray queries are software, and the compute BVH traces
    /// real meshes 3.6-4x faster there (docs/performance/backends.md).
    CpuDevice,
    /// `auto` on a device without VK_KHR_ray_query + VK_KHR_acceleration_structure.
    NoRayQuery,
}

impl BackendReason {
    /// The JSON form (`backend_reason`).
    pub fn name(self) -> &'static str {
        match self {
            BackendReason::Requested => "requested",
            BackendReason::HardwareRayQuery => "hardware ray queries",
            BackendReason::CpuDevice => "CPU implementation: compute BVH is faster than its software ray queries",
            BackendReason::NoRayQuery => "no VK_KHR_ray_query + VK_KHR_acceleration_structure",
        }
    }
}

/// The back-end a choice resolved to on a device, and why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BackendPick {
    pub backend: Backend,
    pub reason: BackendReason,
}

impl BackendChoice {
    pub const ALL: [BackendChoice; 3] = [BackendChoice::Auto, BackendChoice::RayQuery, BackendChoice::Bvh];

    pub fn name(self) -> &'static str {
        match self {
            BackendChoice::Auto => "auto",
            BackendChoice::RayQuery => "rayquery",
            BackendChoice::Bvh => "bvh",
        }
    }

    /// Whether the device should be opened with the ray-query extensions: whenever they might
    /// be used, so that a viewer can switch to them and `auto` can weigh them.
    pub fn wants_ray_query(self) -> bool {
        self != BackendChoice::Bvh
    }

    pub fn resolve(self, gpu: &Gpu) -> Result<BackendPick> {
        let pick = |backend, reason| Ok(BackendPick { backend, reason });
        match self {
            BackendChoice::Bvh => pick(Backend::Bvh, BackendReason::Requested),
            BackendChoice::RayQuery if !gpu.ray_query => {
                let problem = format!("device '{}' has no VK_KHR_ray_query + VK_KHR_acceleration_structure (the bvh back-end needs neither)", gpu.info.name);
                Err(SettingError::new(Setting::Backend, "rayquery", problem).into())
            }
            BackendChoice::RayQuery => pick(Backend::RayQuery, BackendReason::Requested),
            BackendChoice::Auto if gpu.info.is_cpu() => pick(Backend::Bvh, BackendReason::CpuDevice),
            BackendChoice::Auto if gpu.ray_query => pick(Backend::RayQuery, BackendReason::HardwareRayQuery),
            BackendChoice::Auto => pick(Backend::Bvh, BackendReason::NoRayQuery),
        }
    }
}

/// Everything about a frame except the scene.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Specular bounces after the primary hit.
    pub bounces: u32,
    /// Shadow rays per diffuse hit.
    pub light_samples: u32,
    pub exposure: f32,
    pub sampling: SamplingSettings,
    /// What the display image shows (not in the JSON: a debug view is not a setting a run is
    /// measured under).
    #[serde(skip)]
    pub view: View,
}

/// What a frame's display image shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    /// The rendered image.
    #[default]
    Image,
    /// Debug: the image in grey, tinted red by the share of each pixel's finest-level samples
    /// traced this frame (frames that refine).
    Traced,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 512,
            height: 512,
            bounces: 4,
            light_samples: 8,
            exposure: 1.0,
            sampling: SamplingSettings::default(),
            view: View::Image,
        }
    }
}

impl RenderSettings {
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            bail!("image size {}x{} is empty: width and height must be at least 1", self.width, self.height);
        }
        if self.bounces > 64 {
            return Err(SettingError::new(Setting::Bounces, self.bounces, "at most 64").into());
        }
        if self.light_samples > 1024 {
            return Err(SettingError::new(Setting::LightSamples, self.light_samples, "at most 1024").into());
        }
        if !(self.exposure.is_finite() && self.exposure > 0.0) {
            return Err(SettingError::new(Setting::Exposure, self.exposure, "must be a finite positive number").into());
        }
        // Sizes against the device's limits are checked when the frame's images are made
        // (render/targets.rs `check_limits`).
        self.sampling.validate()
    }
}
