//! Everything that touches Vulkan (ash) lives here: instance and device, memory (gpu-allocator),
//! buffers, images, acceleration structures, descriptors, compute pipelines, command submission,
//! timestamps, debug names and validation messages. Nothing in this module knows about trisample.
//!
//! Resources are described by plain `*Desc` structs, created by `Gpu::create_*` returning
//! `Result`, named for the validation layer and RenderDoc, and destroyed when dropped.

mod accel;
mod commands;
mod context;
mod descriptors;
mod gate;
mod limits;
mod pipeline;
mod reflect;
mod resources;
mod samplers;
mod swapchain;
mod textures;
mod validation;

use ash::vk;

pub use accel::{AccelStruct, BlasDesc, TlasDesc, TlasInstance};
pub use commands::{FrameSlot, PassTiming, Recorder};
pub use context::{DeviceInfo, DeviceLimits, DeviceSelector, Gpu, GpuDesc, DISCRETE_MEMORY_ENV};
pub use descriptors::{Binding, DescriptorSet, SAMPLED_ARRAY_LEN};
pub use gate::HostGate;
pub use gpu_allocator::MemoryLocation;
pub use limits::{subgroup_names, StageResources};
pub use pipeline::{ComputePipeline, ComputePipelineDesc};
pub use reflect::{reflect, reflect_bindings, reflect_local_size, ReflectedBinding, Reflection};
pub use resources::{full_mip_chain, Buffer, BufferDesc, BufferUsage, Format, Image, ImageDesc, ImageUsage};
pub use samplers::{Filter, Sampler, SamplerInfo, Wrap};
pub use swapchain::{
    surface_instance_extensions, swapchain_device_extensions, PresentTarget, Presented, Swapchain, FRAMES_IN_FLIGHT,
};
pub use validation::ValidationLog;

/// A Vulkan call that failed, named so the error says which one.
/// (`vk` stays inside this module: the rest of trisample speaks in `BufferUsage`, `Format`…)
#[derive(Debug, thiserror::Error)]
#[error("{call} failed: {result:?}")]
pub struct VkError {
    pub call: &'static str,
    pub result: vk::Result,
}

/// Attaches the failing call's name to a raw Vulkan result.
pub(crate) trait VkContext<T> {
    fn vk(self, call: &'static str) -> anyhow::Result<T>;
}

impl<T> VkContext<T> for Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> anyhow::Result<T> {
        self.map_err(|result| VkError { call, result }.into())
    }
}
