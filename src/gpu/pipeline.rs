//! Compute pipelines from SPIR-V, with their set layout (reflected from the SPIR-V), push
//! constants and specialisation.

use super::context::{Gpu, Shared};
use super::limits::{subgroup_names, StageResources};
use super::reflect::{reflect, ReflectedBinding, Reflection};
use super::VkContext;
use anyhow::{bail, Result};
use ash::vk;
use std::ffi::CStr;
use std::sync::Arc;

/// A compute pipeline to create. Its set-0 layout is the SPIR-V's own; specialisation constants
/// are (constant_id, u32 value).
pub struct ComputePipelineDesc<'a> {
    pub name: &'a str,
    pub spirv: &'a [u8],
    pub push_constant_size: u32,
    pub specialization: &'a [(u32, u32)],
}

pub struct ComputePipeline {
    pub name: String,
    pub pipeline: vk::Pipeline,
    pub layout: vk::PipelineLayout,
    pub set_layout: vk::DescriptorSetLayout,
    /// Set 0 as the shader declares it.
    pub bindings: Vec<ReflectedBinding>,
    shared: Arc<Shared>,
}

impl ComputePipeline {
    /// Whether set 0 has a binding of this name (a pass that offers a superset, such as every
    /// scene binding, keeps those its shader reads).
    pub fn declares(&self, name: &str) -> bool {
        self.bindings.iter().any(|b| b.name == name)
    }
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        let dev = &self.shared.device;
        unsafe {
            dev.destroy_pipeline(self.pipeline, None);
            dev.destroy_pipeline_layout(self.layout, None);
            dev.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

impl Gpu {
    /// The shader's workgroup fits this device: a clear error here rather than a failed or
    /// undefined dispatch on a device with smaller limits than the one it was written on.
    fn check_workgroup(&self, desc: &ComputePipelineDesc, size: [u32; 3]) -> Result<()> {
        let (max, max_total) =
            (self.limits.max_compute_work_group_size, self.limits.max_compute_work_group_invocations);
        let total: u64 = size.iter().map(|&s| u64::from(s)).product();
        if size.iter().zip(max).any(|(&s, m)| s > m) || total > u64::from(max_total) {
            bail!(
                "pipeline '{}': workgroup {}x{}x{} ({total} invocations) exceeds device '{}' (at most {}x{}x{}, {max_total} invocations)",
                desc.name, size[0], size[1], size[2], self.info.name, max[0], max[1], max[2]
            );
        }
        Ok(())
    }

    /// The shader's descriptors, push constants and shared memory fit this device's per-stage
    /// limits (Vulkan guarantees only 4 storage buffers and 4 storage images; the trace passes
    /// bind more): an error naming each kind over its limit, before Vulkan sees the layout.
    fn check_stage_resources(&self, desc: &ComputePipelineDesc, shader: &Reflection) -> Result<()> {
        let used = StageResources::of_shader(&shader.bindings, desc.push_constant_size, shader.shared_memory_bytes);
        let over = used.exceeded(&self.limits.stage);
        if !over.is_empty() {
            bail!(
                "pipeline '{}' needs more than device '{}' allows a compute stage: {}",
                desc.name,
                self.info.name,
                over.join(", ")
            );
        }
        Ok(())
    }

    /// The shader's subgroup operations are ones this device offers compute shaders: Vulkan
    /// requires only the basic ones, and the compaction passes ballot.
    fn check_subgroups(&self, desc: &ComputePipelineDesc, shader: &Reflection) -> Result<()> {
        let missing = shader.subgroup_operations & !vk::SubgroupFeatureFlags::from_raw(self.limits.subgroup_operations);
        if !missing.is_empty() {
            bail!(
                "pipeline '{}' uses subgroup operations device '{}' does not offer compute shaders: {} (VkPhysicalDeviceSubgroupProperties)",
                desc.name,
                self.info.name,
                subgroup_names(missing).join(", ")
            );
        }
        Ok(())
    }

    pub fn create_compute_pipeline(&self, desc: &ComputePipelineDesc) -> Result<ComputePipeline> {
        if !desc.spirv.len().is_multiple_of(4) || desc.spirv.is_empty() {
            bail!("pipeline '{}': SPIR-V is not a whole number of words", desc.name);
        }
        let dev = self.device();
        let shader = reflect(desc.spirv).map_err(|e| anyhow::anyhow!("pipeline '{}': {e:#}", desc.name))?;
        self.check_workgroup(desc, shader.local_size)?;
        self.check_stage_resources(desc, &shader)?;
        self.check_subgroups(desc, &shader)?;
        let bindings = shader.bindings;
        let layout_bindings: Vec<_> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.kind)
                    .descriptor_count(b.count)
                    .stage_flags(vk::ShaderStageFlags::COMPUTE)
            })
            .collect();
        let set_layout = unsafe {
            dev.create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(&layout_bindings),
                None,
            )
        }
        .vk("vkCreateDescriptorSetLayout")?;
        let mut pipe = ComputePipeline {
            name: desc.name.to_string(),
            pipeline: vk::Pipeline::null(),
            layout: vk::PipelineLayout::null(),
            set_layout,
            bindings,
            shared: self.shared.clone(),
        };
        let ranges = [vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::COMPUTE,
            offset: 0,
            size: desc.push_constant_size,
        }];
        let set_layouts = [set_layout];
        let mut layout_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        if desc.push_constant_size > 0 {
            layout_info = layout_info.push_constant_ranges(&ranges);
        }
        pipe.layout = unsafe { dev.create_pipeline_layout(&layout_info, None) }.vk("vkCreatePipelineLayout")?;
        let words: Vec<u32> = bytemuck::pod_collect_to_vec(desc.spirv);
        let module = unsafe { dev.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None) }
            .vk("vkCreateShaderModule")?;
        let entries: Vec<_> = desc
            .specialization
            .iter()
            .enumerate()
            .map(|(i, &(id, _))| vk::SpecializationMapEntry { constant_id: id, offset: (i * 4) as u32, size: 4 })
            .collect();
        let data: Vec<u32> = desc.specialization.iter().map(|&(_, v)| v).collect();
        let spec = vk::SpecializationInfo::default().map_entries(&entries).data(bytemuck::cast_slice(&data));
        let entry: &CStr = c"main";
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module)
            .name(entry)
            .specialization_info(&spec);
        let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(pipe.layout);
        let created = unsafe { dev.create_compute_pipelines(vk::PipelineCache::null(), &[info], None) };
        unsafe { dev.destroy_shader_module(module, None) };
        pipe.pipeline = created.map_err(|(_, e)| e).vk("vkCreateComputePipelines")?[0];
        self.name(pipe.pipeline, desc.name);
        self.name(pipe.layout, &format!("{}.layout", desc.name));
        self.name(set_layout, &format!("{}.set_layout", desc.name));
        Ok(pipe)
    }
}
