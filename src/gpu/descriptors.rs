//! Descriptor sets: allocated from the GPU's pool for a pipeline's layout and written once.
//! Resources are bound by the names the shader gives its bindings (`reflect.rs`), so binding
//! numbers live in the GLSL alone; a name the shader lacks, or one it has that is not given, is
//! an error naming both.

use super::accel::AccelStruct;
use super::context::{Gpu, Shared};
use super::pipeline::ComputePipeline;
use super::resources::{Buffer, Image};
use super::samplers::Sampler;
use super::VkContext;
use anyhow::{bail, Result};
use ash::vk;
use std::sync::Arc;

/// Elements of the texture array the shaders declare (their MAX_TEXTURES; checked against the
/// reflected array size when a set is written).
pub const SAMPLED_ARRAY_LEN: u32 = 16;

/// What one binding of a set points at.
#[derive(Clone, Copy)]
pub enum Binding<'a> {
    Uniform(&'a Buffer),
    Storage(&'a Buffer),
    Image(&'a Image),
    Accel(&'a AccelStruct),
    /// An array of combined image samplers (images in SHADER_READ_ONLY_OPTIMAL), one per element
    /// of the binding's array.
    SampledArray(&'a [(&'a Image, &'a Sampler)]),
}

impl Binding<'_> {
    pub(crate) fn kind(&self) -> vk::DescriptorType {
        match self {
            Binding::Uniform(_) => vk::DescriptorType::UNIFORM_BUFFER,
            Binding::Storage(_) => vk::DescriptorType::STORAGE_BUFFER,
            Binding::Image(_) => vk::DescriptorType::STORAGE_IMAGE,
            Binding::Accel(_) => vk::DescriptorType::ACCELERATION_STRUCTURE_KHR,
            Binding::SampledArray(_) => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        }
    }
}

pub struct DescriptorSet {
    pub raw: vk::DescriptorSet,
    pool: vk::DescriptorPool,
    shared: Arc<Shared>,
}

impl Drop for DescriptorSet {
    fn drop(&mut self) {
        unsafe {
            let _ = self.shared.device.free_descriptor_sets(self.pool, &[self.raw]);
        }
    }
}

impl Gpu {
    /// A set for `pipeline`'s layout with every binding it declares written, by name.
    pub fn create_descriptor_set(
        &self,
        name: &str,
        pipeline: &ComputePipeline,
        bindings: &[(&str, Binding)],
    ) -> Result<DescriptorSet> {
        let declared = || pipeline.bindings.iter().map(|b| b.name.as_str()).collect::<Vec<_>>().join(", ");
        for (given, _) in bindings {
            if !pipeline.bindings.iter().any(|b| b.name == *given) {
                bail!(
                    "descriptor set '{name}': pipeline '{}' has no binding '{given}' (it has {})",
                    pipeline.name,
                    declared()
                );
            }
        }
        for b in &pipeline.bindings {
            match bindings.iter().find(|(given, _)| *given == b.name) {
                None => {
                    bail!("descriptor set '{name}': binding '{}' of pipeline '{}' not given", b.name, pipeline.name)
                }
                Some((_, r)) if r.kind() != b.kind => {
                    bail!(
                        "descriptor set '{name}': '{}' is {:?}, pipeline '{}' wants {:?}",
                        b.name,
                        r.kind(),
                        pipeline.name,
                        b.kind
                    )
                }
                Some((_, Binding::SampledArray(items))) if items.len() != b.count as usize => {
                    bail!(
                        "descriptor set '{name}': '{}' needs {} image-sampler pairs, got {}",
                        b.name,
                        b.count,
                        items.len()
                    )
                }
                _ => {}
            }
        }
        let dev = self.device();
        let layouts = [pipeline.set_layout];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.descriptor_pool).set_layouts(&layouts);
        let raw = unsafe { dev.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?[0];
        let set = DescriptorSet { raw, pool: self.descriptor_pool, shared: self.shared.clone() };
        self.name(raw, name);
        for b in &pipeline.bindings {
            let (_, resource) = bindings.iter().find(|(given, _)| *given == b.name).expect("checked above");
            write_binding(dev, raw, b.binding, resource);
        }
        Ok(set)
    }
}

fn write_binding(dev: &ash::Device, set: vk::DescriptorSet, slot: u32, binding: &Binding) {
    let base = vk::WriteDescriptorSet::default().dst_set(set).dst_binding(slot).descriptor_type(binding.kind());
    match binding {
        Binding::Uniform(b) | Binding::Storage(b) => {
            let info = [vk::DescriptorBufferInfo { buffer: b.raw, offset: 0, range: vk::WHOLE_SIZE }];
            unsafe { dev.update_descriptor_sets(&[base.buffer_info(&info)], &[]) };
        }
        Binding::Image(img) => {
            let info = [vk::DescriptorImageInfo {
                sampler: vk::Sampler::null(),
                image_view: img.view,
                image_layout: vk::ImageLayout::GENERAL,
            }];
            unsafe { dev.update_descriptor_sets(&[base.image_info(&info)], &[]) };
        }
        Binding::Accel(a) => {
            let handles = [a.raw];
            let mut as_info =
                vk::WriteDescriptorSetAccelerationStructureKHR::default().acceleration_structures(&handles);
            // push_next does not set the count of the outer write for acceleration structures.
            let write = base.descriptor_count(1).push_next(&mut as_info);
            unsafe { dev.update_descriptor_sets(&[write], &[]) };
        }
        Binding::SampledArray(items) => {
            let info: Vec<_> = items
                .iter()
                .map(|(img, s)| vk::DescriptorImageInfo {
                    sampler: s.raw,
                    image_view: img.view,
                    image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                })
                .collect();
            unsafe { dev.update_descriptor_sets(&[base.image_info(&info)], &[]) };
        }
    }
}
