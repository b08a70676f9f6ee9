//! The compute pipelines of a frame, one per pass kind.

use super::scene_gpu::SceneBuffers;
use crate::accel::SceneAccel;
use crate::gpu::{vk, ComputePipeline, ComputePipelineDesc, Gpu};
use crate::layout::{DecidePush, RefinePush, ResolvePush, TonemapPush, TracePush};
use crate::scene::ShadingFeatures;
use crate::shaders::{self, Backend};
use anyhow::Result;

const IMAGE: vk::DescriptorType = vk::DescriptorType::STORAGE_IMAGE;
const STORAGE: vk::DescriptorType = vk::DescriptorType::STORAGE_BUFFER;

pub(crate) struct Pipelines {
    pub trace: ComputePipeline,
    pub decide: ComputePipeline,
    pub refine: ComputePipeline,
    pub resolve: ComputePipeline,
    pub tonemap: ComputePipeline,
    pub copy: ComputePipeline,
}

fn create(
    gpu: &Gpu,
    name: &str,
    spirv: &[u8],
    bindings: &[(u32, vk::DescriptorType)],
    push: usize,
) -> Result<ComputePipeline> {
    gpu.create_compute_pipeline(&ComputePipelineDesc {
        name,
        spirv,
        bindings,
        push_constant_size: push as u32,
        specialization: &[],
    })
}

impl Pipelines {
    pub fn new(gpu: &Gpu, backend: Backend, features: &ShadingFeatures) -> Result<Pipelines> {
        let mut trace_bindings = vec![
            (0, vk::DescriptorType::UNIFORM_BUFFER),
            (5, STORAGE),
            (6, IMAGE),
            (7, IMAGE),
            (10, STORAGE),
            (11, STORAGE),
            (12, STORAGE),
        ];
        // The scene's bindings (triangles, shading, materials, lights, textures, per-triangle
        // inputs, sky): one group, matching SceneBuffers::bindings.
        trace_bindings.extend(SceneBuffers::layout());
        trace_bindings.extend(SceneAccel::layout(backend));
        let size = std::mem::size_of::<TracePush>();
        Ok(Pipelines {
            trace: gpu.create_compute_pipeline(&ComputePipelineDesc {
                name: &format!("level_trace.{backend}"),
                spirv: shaders::level_trace(backend),
                bindings: &trace_bindings,
                push_constant_size: size as u32,
                specialization: &shading_constants(features),
            })?,
            decide: create(
                gpu,
                "decide",
                shaders::DECIDE,
                &[(0, IMAGE), (1, STORAGE)],
                std::mem::size_of::<DecidePush>(),
            )?,
            refine: create(
                gpu,
                "refine",
                shaders::REFINE,
                &[
                    (0, IMAGE),
                    (1, IMAGE),
                    (2, IMAGE),
                    (3, IMAGE),
                    (4, STORAGE),
                    (5, STORAGE),
                    (6, STORAGE),
                    (7, STORAGE),
                ],
                std::mem::size_of::<RefinePush>(),
            )?,
            resolve: create(
                gpu,
                "resolve",
                shaders::RESOLVE,
                &[(0, IMAGE), (1, IMAGE)],
                std::mem::size_of::<ResolvePush>(),
            )?,
            tonemap: create(
                gpu,
                "tonemap",
                shaders::TONEMAP,
                &[(0, IMAGE), (1, STORAGE), (2, STORAGE)],
                std::mem::size_of::<TonemapPush>(),
            )?,
            copy: create(gpu, "copy_image", shaders::COPY_IMAGE, &[(0, IMAGE), (1, STORAGE)], 16)?,
        })
    }
}

/// The specialisation constants of shade.glsl and trace_api.glsl (constant_id 0 to 10).
fn shading_constants(f: &ShadingFeatures) -> [(u32, u32); 11] {
    [
        (0, f.reflection as u32),
        (1, f.refraction as u32),
        (2, f.glossy as u32),
        (3, f.punctual as u32),
        (4, f.textures as u32),
        (5, f.material_maps as u32),
        (6, f.normal_maps as u32),
        (7, f.alpha_mask as u32),
        (8, f.vertex_colors as u32),
        (9, f.sky as u32),
        (10, f.texture_arrays),
    ]
}
