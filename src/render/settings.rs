//! A frame's settings and the back-end choice, checked before any GPU work.

use crate::gpu::Gpu;
use crate::sampling::SamplingSettings;
use crate::shaders::Backend;
use anyhow::{bail, Result};

/// Which trace back-end to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackendChoice {
    /// Ray query when the device has VK_KHR_ray_query + VK_KHR_acceleration_structure, else bvh.
    #[default]
    Auto,
    RayQuery,
    Bvh,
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

    pub fn resolve(self, gpu: &Gpu) -> Result<Backend> {
        Ok(match self {
            BackendChoice::Bvh => Backend::Bvh,
            BackendChoice::RayQuery if !gpu.ray_query => {
                bail!("--backend rayquery: device '{}' has no VK_KHR_ray_query + VK_KHR_acceleration_structure (try --backend bvh)", gpu.info.name)
            }
            BackendChoice::RayQuery => Backend::RayQuery,
            BackendChoice::Auto if gpu.ray_query => Backend::RayQuery,
            BackendChoice::Auto => Backend::Bvh,
        })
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
        }
    }
}

impl RenderSettings {
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            bail!("image size {}x{} is empty: width and height must be at least 1", self.width, self.height);
        }
        if self.bounces > 64 {
            bail!("--bounces {}: at most 64", self.bounces);
        }
        if self.light_samples > 1024 {
            bail!("--light-samples {}: at most 1024", self.light_samples);
        }
        if !(self.exposure.is_finite() && self.exposure > 0.0) {
            bail!("--exposure {}: must be a finite positive number", self.exposure);
        }
        // Sizes against the device's limits are checked when the frame's images are made
        // (render/targets.rs `check_limits`).
        self.sampling.validate()
    }
}
