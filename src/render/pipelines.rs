//! The compute pipelines of a frame, one per pass kind. Their descriptor layouts come from the
//! SPIR-V (the GLSL declares each binding once); descriptor sets bind resources by name.

use crate::gpu::{ComputePipeline, ComputePipelineDesc, Gpu};
use crate::layout::{CoverPush, DecidePush, PostPush, RefinePush, ResolvePush, TemporalPush, TracePush};
use crate::scene::ShadingFeatures;
use crate::shaders::{self, Backend};
use anyhow::Result;

pub(crate) struct Pipelines {
    pub trace: ComputePipeline,
    pub decide: ComputePipeline,
    /// Coverage for thin features: slivers flag a decided level's samples (issue 13).
    pub cover: ComputePipeline,
    pub refine: ComputePipeline,
    pub resolve: ComputePipeline,
    /// The passes of the methods users pick instead (issue 12).
    pub fxaa: ComputePipeline,
    pub upscale: ComputePipeline,
    pub sharpen: ComputePipeline,
    pub reconstruct: ComputePipeline,
    pub mask: ComputePipeline,
    pub combine: ComputePipeline,
    /// Reuse across frames (issue 14).
    pub temporal: ComputePipeline,
}

const POST: usize = std::mem::size_of::<PostPush>();

fn create(gpu: &Gpu, name: &str, spirv: &[u8], push: usize, specialization: &[(u32, u32)]) -> Result<ComputePipeline> {
    gpu.create_compute_pipeline(&ComputePipelineDesc { name, spirv, push_constant_size: push as u32, specialization })
}

impl Pipelines {
    pub fn new(gpu: &Gpu, backend: Backend, features: &ShadingFeatures) -> Result<Pipelines> {
        Ok(Pipelines {
            trace: create(
                gpu,
                &format!("level_trace.{backend}"),
                shaders::level_trace(backend),
                std::mem::size_of::<TracePush>(),
                &shading_constants(features),
            )?,
            decide: create(gpu, "decide", shaders::DECIDE, std::mem::size_of::<DecidePush>(), &[])?,
            cover: create(gpu, "cover", shaders::COVER, std::mem::size_of::<CoverPush>(), &[])?,
            refine: create(gpu, "refine", shaders::REFINE, std::mem::size_of::<RefinePush>(), &[])?,
            resolve: create(gpu, "resolve", shaders::RESOLVE, std::mem::size_of::<ResolvePush>(), &[])?,
            fxaa: create(gpu, "fxaa", shaders::FXAA, POST, &[])?,
            upscale: create(gpu, "upscale", shaders::UPSCALE, POST, &[])?,
            sharpen: create(gpu, "sharpen", shaders::SHARPEN, POST, &[])?,
            reconstruct: create(gpu, "reconstruct", shaders::RECONSTRUCT, POST, &[])?,
            mask: create(gpu, "mask", shaders::MASK, POST, &[])?,
            combine: create(gpu, "combine", shaders::COMBINE, POST, &[])?,
            temporal: create(gpu, "temporal", shaders::TEMPORAL, std::mem::size_of::<TemporalPush>(), &[])?,
        })
    }
}

/// The specialisation constants of shade.glsl and trace_api.glsl (constant_id 0 to 10).
pub(crate) fn shading_constants(f: &ShadingFeatures) -> [(u32, u32); 11] {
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
