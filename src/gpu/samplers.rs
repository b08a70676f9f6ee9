//! Samplers: how compute shaders read a texture between texels, between mip levels and
//! outside [0, 1].

use super::context::{Gpu, Shared};
use super::VkContext;
use anyhow::Result;
use ash::vk;
use std::sync::Arc;

/// A sampler (see [`SamplerInfo`]).
pub struct Sampler {
    pub raw: vk::Sampler,
    shared: Arc<Shared>,
}

impl Drop for Sampler {
    fn drop(&mut self) {
        unsafe { self.shared.device.destroy_sampler(self.raw, None) };
    }
}

impl Gpu {
    /// A trilinear, REPEAT-wrapping sampler over all mip levels.
    pub fn create_sampler(&self, name: &str) -> Result<Sampler> {
        self.create_sampler_with(name, &SamplerInfo::default())
    }

    /// A sampler with the given wrap modes and filters (`mipmap: None` samples level 0 only).
    pub fn create_sampler_with(&self, name: &str, s: &SamplerInfo) -> Result<Sampler> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(s.mag.vk())
            .min_filter(s.min.vk())
            .mipmap_mode(s.mipmap.unwrap_or(Filter::Nearest).vk_mipmap())
            .address_mode_u(s.wrap_u.vk())
            .address_mode_v(s.wrap_v.vk())
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .min_lod(0.0)
            .max_lod(if s.mipmap.is_some() { vk::LOD_CLAMP_NONE } else { 0.0 });
        let raw = unsafe { self.device().create_sampler(&info, None) }.vk("vkCreateSampler")?;
        self.name(raw, name);
        Ok(Sampler { raw, shared: self.shared.clone() })
    }
}

/// How a sampler reads between texels and mip levels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    Nearest,
    Linear,
}

/// What a sampler does outside [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

impl Filter {
    fn vk(self) -> vk::Filter {
        match self {
            Filter::Nearest => vk::Filter::NEAREST,
            Filter::Linear => vk::Filter::LINEAR,
        }
    }

    fn vk_mipmap(self) -> vk::SamplerMipmapMode {
        match self {
            Filter::Nearest => vk::SamplerMipmapMode::NEAREST,
            Filter::Linear => vk::SamplerMipmapMode::LINEAR,
        }
    }
}

impl Wrap {
    fn vk(self) -> vk::SamplerAddressMode {
        match self {
            Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
            Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
            Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        }
    }
}

/// What a sampler does (see [`Gpu::create_sampler_with`]); the default is REPEAT trilinear.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SamplerInfo {
    pub wrap_u: Wrap,
    pub wrap_v: Wrap,
    pub mag: Filter,
    pub min: Filter,
    /// Filtering between mip levels; None: level 0 only.
    pub mipmap: Option<Filter>,
}

impl Default for SamplerInfo {
    fn default() -> Self {
        SamplerInfo {
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            mag: Filter::Linear,
            min: Filter::Linear,
            mipmap: Some(Filter::Linear),
        }
    }
}
