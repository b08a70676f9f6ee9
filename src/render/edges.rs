//! The reference's edge pixels (the missed-features figure): a pixel whose
//! reference-rate primary rays hit more than one object or material (or hit and miss). Traced
//! by shaders/edge_ids.comp, on demand: its pipeline is made the first time a bench asks; it
//! compares the renderer's object keys (`objects.rs`).

use super::{RenderSettings, Renderer};
use crate::gpu::{Binding, BufferDesc, BufferUsage, ComputePipeline, ComputePipelineDesc, MemoryLocation};
use crate::layout::FrameUniforms;
use crate::shaders;
use anyhow::{bail, Result};

pub(super) struct EdgePass {
    pipeline: ComputePipeline,
}

impl Renderer {
    /// One bool per screen pixel of `settings`' frame: true where the `factor` × `factor`
    /// primary rays of the reference's sample positions do not all hit the same object and
    /// material.
    pub fn edge_mask(&mut self, settings: &RenderSettings, factor: u32) -> Result<Vec<bool>> {
        settings.validate()?;
        if factor == 0 || factor > 64 {
            bail!("edge mask: factor {factor} must be from 1 to 64");
        }
        if self.in_flight() > 0 {
            bail!("edge mask: {} frame(s) still in flight", self.in_flight());
        }
        if self.edges.is_none() {
            self.edges = Some(self.make_edge_pass()?);
        }
        let pass = self.edges.as_ref().expect("just made");
        let gpu = &self.gpu;
        let px = u64::from(settings.width) * u64::from(settings.height);
        let usage = BufferUsage::STORAGE | BufferUsage::TRANSFER_SRC;
        let out = gpu.create_buffer(&BufferDesc::new("edges.out", 4 * px, usage, MemoryLocation::GpuOnly))?;
        let host = gpu.create_buffer(&BufferDesc::new(
            "edges.readback",
            4 * px,
            BufferUsage::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        ))?;
        let textures = self.scene_buffers.texture_slots();
        let mut bindings = self.scene_buffers.bindings(&textures);
        bindings.extend(self.accel.bindings());
        bindings.extend([
            ("FrameBlock", Binding::Uniform(&self.frame_ubo)),
            ("ObjectKeys", Binding::Storage(&self.object_keys)),
            ("Edges", Binding::Storage(&out)),
        ]);
        // Only primary rays: the scene bindings shade.glsl declares but the pass never reads are
        // not in its layout.
        bindings.retain(|(name, _)| pass.pipeline.declares(name));
        let set = gpu.create_descriptor_set("edges", &pass.pipeline, &bindings)?;
        let uniforms: FrameUniforms = self.frame_uniforms(settings);
        let push: [u32; 4] = [settings.width, settings.height, factor, 0];
        gpu.run_once("edges", |rec| {
            rec.barrier();
            rec.update(&self.frame_ubo, 0, bytemuck::bytes_of(&uniforms));
            rec.barrier();
            rec.dispatch(
                &pass.pipeline,
                &set,
                bytemuck::bytes_of(&push),
                super::groups(settings.width, settings.height),
            );
            rec.barrier();
            rec.copy_buffer(&out, &host, 4 * px);
            rec.barrier_to_host();
            Ok(())
        })?;
        Ok(host.read::<u32>()?.into_iter().take(px as usize).map(|e| e != 0).collect())
    }

    fn make_edge_pass(&self) -> Result<EdgePass> {
        let pipeline = self.gpu.create_compute_pipeline(&ComputePipelineDesc {
            name: &format!("edge_ids.{}", self.backend),
            spirv: shaders::edge_ids(self.backend),
            push_constant_size: 16,
            specialization: &super::passes::shading_constants(&self.features, false),
        })?;
        Ok(EdgePass { pipeline })
    }
}
