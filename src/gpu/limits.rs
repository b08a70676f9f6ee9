//! What one compute stage asks of a device: its descriptors by kind, push constants and shared
//! memory, set against the device's per-stage limits. Vulkan guarantees little here (4 storage
//! buffers and 4 storage images a stage), and trisample's trace passes need more, as every
//! renderer of a scene with materials, lights and a tree does; desktop GPUs allow thousands. So
//! each pipeline is checked against its own device when it is created, and a device that allows
//! less gets an error naming the pipeline, the kind and both counts, not a failed or undefined
//! pipeline creation.

use super::reflect::ReflectedBinding;
use ash::vk;

/// Per-stage counts: what a shader uses, or what a device allows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct StageResources {
    /// Samplers, a combined image sampler counting as one.
    pub samplers: u32,
    pub uniform_buffers: u32,
    pub storage_buffers: u32,
    /// Sampled images, a combined image sampler counting as one.
    pub sampled_images: u32,
    pub storage_images: u32,
    pub acceleration_structures: u32,
    /// The descriptors `maxPerStageResources` counts: every kind but plain samplers and
    /// acceleration structures.
    pub resources: u32,
    pub push_constant_bytes: u32,
    pub shared_memory_bytes: u32,
}

impl StageResources {
    /// What Vulkan requires of every device (the specification's table of required limits; 16
    /// acceleration structures with VK_KHR_acceleration_structure).
    pub const GUARANTEED: StageResources = StageResources {
        samplers: 16,
        uniform_buffers: 12,
        storage_buffers: 4,
        sampled_images: 16,
        storage_images: 4,
        acceleration_structures: 16,
        resources: 128,
        push_constant_bytes: 128,
        shared_memory_bytes: 16384,
    };

    /// What one stage of a pipeline with one descriptor set may use on this device: the lower of
    /// the per-stage and the per-set limit of each kind (trisample's pipelines have one set and
    /// one stage, so both apply to the same count).
    pub fn of_device(
        l: &vk::PhysicalDeviceLimits,
        accel: Option<&vk::PhysicalDeviceAccelerationStructurePropertiesKHR>,
    ) -> Self {
        StageResources {
            samplers: l.max_per_stage_descriptor_samplers.min(l.max_descriptor_set_samplers),
            uniform_buffers: l.max_per_stage_descriptor_uniform_buffers.min(l.max_descriptor_set_uniform_buffers),
            storage_buffers: l.max_per_stage_descriptor_storage_buffers.min(l.max_descriptor_set_storage_buffers),
            sampled_images: l.max_per_stage_descriptor_sampled_images.min(l.max_descriptor_set_sampled_images),
            storage_images: l.max_per_stage_descriptor_storage_images.min(l.max_descriptor_set_storage_images),
            acceleration_structures: accel.map_or(0, |a| {
                a.max_per_stage_descriptor_acceleration_structures.min(a.max_descriptor_set_acceleration_structures)
            }),
            resources: l.max_per_stage_resources,
            push_constant_bytes: l.max_push_constants_size,
            shared_memory_bytes: l.max_compute_shared_memory_size,
        }
    }

    /// What a shader with these set-0 bindings, push constants and shared memory uses.
    pub fn of_shader(bindings: &[ReflectedBinding], push_constant_bytes: u32, shared_memory_bytes: u32) -> Self {
        let mut used = StageResources { push_constant_bytes, shared_memory_bytes, ..Default::default() };
        for b in bindings {
            let n = b.count;
            match b.kind {
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER => {
                    used.samplers += n;
                    used.sampled_images += n;
                }
                vk::DescriptorType::SAMPLER => used.samplers += n,
                vk::DescriptorType::SAMPLED_IMAGE => used.sampled_images += n,
                vk::DescriptorType::STORAGE_IMAGE => used.storage_images += n,
                vk::DescriptorType::STORAGE_BUFFER => used.storage_buffers += n,
                vk::DescriptorType::UNIFORM_BUFFER => used.uniform_buffers += n,
                _ => {}
            }
            match b.kind {
                vk::DescriptorType::ACCELERATION_STRUCTURE_KHR => used.acceleration_structures += n,
                vk::DescriptorType::SAMPLER => {}
                _ => used.resources += n,
            }
        }
        used
    }

    /// The kinds and their counts, in the order errors list them.
    fn entries(&self) -> [(&'static str, u32); 9] {
        [
            ("samplers", self.samplers),
            ("uniform buffers", self.uniform_buffers),
            ("storage buffers", self.storage_buffers),
            ("sampled images", self.sampled_images),
            ("storage images", self.storage_images),
            ("acceleration structures", self.acceleration_structures),
            ("descriptors in all (maxPerStageResources)", self.resources),
            ("push-constant bytes", self.push_constant_bytes),
            ("shared-memory bytes", self.shared_memory_bytes),
        ]
    }

    /// Each kind this use exceeds the limits by, as "storage images: 6 (at most 4)"; empty where
    /// it fits.
    pub fn exceeded(&self, limits: &StageResources) -> Vec<String> {
        self.entries()
            .into_iter()
            .zip(limits.entries())
            .filter(|((_, used), (_, max))| used > max)
            .map(|((what, used), (_, max))| format!("{what}: {used} (at most {max})"))
            .collect()
    }

    /// The larger of each count (the most any one of several shaders uses).
    pub fn max(self, o: StageResources) -> StageResources {
        StageResources {
            samplers: self.samplers.max(o.samplers),
            uniform_buffers: self.uniform_buffers.max(o.uniform_buffers),
            storage_buffers: self.storage_buffers.max(o.storage_buffers),
            sampled_images: self.sampled_images.max(o.sampled_images),
            storage_images: self.storage_images.max(o.storage_images),
            acceleration_structures: self.acceleration_structures.max(o.acceleration_structures),
            resources: self.resources.max(o.resources),
            push_constant_bytes: self.push_constant_bytes.max(o.push_constant_bytes),
            shared_memory_bytes: self.shared_memory_bytes.max(o.shared_memory_bytes),
        }
    }
}

/// The subgroup operations of `ops`, by the names of their GLSL extensions
/// (`GL_KHR_shader_subgroup_<name>`).
pub fn subgroup_names(ops: vk::SubgroupFeatureFlags) -> Vec<&'static str> {
    use vk::SubgroupFeatureFlags as F;
    let names = [
        (F::BASIC, "basic"),
        (F::VOTE, "vote"),
        (F::ARITHMETIC, "arithmetic"),
        (F::BALLOT, "ballot"),
        (F::SHUFFLE, "shuffle"),
        (F::SHUFFLE_RELATIVE, "shuffle_relative"),
        (F::CLUSTERED, "clustered"),
        (F::QUAD, "quad"),
    ];
    names.iter().filter(|(f, _)| ops.contains(*f)).map(|(_, n)| *n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binding(name: &str, kind: vk::DescriptorType, count: u32) -> ReflectedBinding {
        ReflectedBinding { name: name.into(), binding: 0, kind, count }
    }

    #[test]
    fn a_combined_sampler_counts_as_a_sampler_and_an_image_and_plain_samplers_and_accels_are_no_resources() {
        let b = [
            binding("tex", vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 8),
            binding("out", vk::DescriptorType::STORAGE_IMAGE, 1),
            binding("tlas", vk::DescriptorType::ACCELERATION_STRUCTURE_KHR, 1),
            binding("list", vk::DescriptorType::STORAGE_BUFFER, 1),
            binding("frame", vk::DescriptorType::UNIFORM_BUFFER, 1),
            binding("nearest", vk::DescriptorType::SAMPLER, 2),
        ];
        let used = StageResources::of_shader(&b, 64, 100);
        let want = StageResources {
            samplers: 10,
            uniform_buffers: 1,
            storage_buffers: 1,
            sampled_images: 8,
            storage_images: 1,
            acceleration_structures: 1,
            resources: 11,
            push_constant_bytes: 64,
            shared_memory_bytes: 100,
        };
        assert_eq!(used, want);
        assert!(used.exceeded(&StageResources::GUARANTEED).is_empty());
    }

    #[test]
    fn every_kind_past_its_limit_is_named_with_both_counts() {
        let used = StageResources { storage_images: 6, push_constant_bytes: 256, ..Default::default() };
        let limits = StageResources { storage_images: 4, push_constant_bytes: 256, ..StageResources::GUARANTEED };
        assert_eq!(used.exceeded(&limits), ["storage images: 6 (at most 4)"]);
        let tight = StageResources { push_constant_bytes: 128, ..limits };
        assert_eq!(used.exceeded(&tight), ["storage images: 6 (at most 4)", "push-constant bytes: 256 (at most 128)"]);
    }
}
