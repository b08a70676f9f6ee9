//! The reference's edge pixels (issue 12's missed-features figure): a pixel whose
//! reference-rate primary rays hit more than one object or material (or hit and miss). Traced
//! by shaders/edge_ids.comp, on demand: its pipeline and the per-triangle object ids are made the
//! first time a bench asks.

use super::{RenderSettings, Renderer};
use crate::gpu::{Binding, Buffer, BufferDesc, BufferUsage, ComputePipeline, ComputePipelineDesc, MemoryLocation};
use crate::layout::FrameUniforms;
use crate::shaders;
use anyhow::{bail, Result};

pub(super) struct EdgePass {
    pipeline: ComputePipeline,
    /// (instance, material) of every world triangle.
    objects: Buffer,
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
        let mut bindings = self.accel.bindings();
        bindings.extend([
            ("FrameBlock", Binding::Uniform(&self.frame_ubo)),
            ("TriObjects", Binding::Storage(&pass.objects)),
            ("Edges", Binding::Storage(&out)),
        ]);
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
        let geo = &self.scene_buffers.geo;
        let mut objects = Vec::with_capacity(geo.material.len());
        for (i, range) in geo.instance_first.iter().enumerate() {
            let end = geo.instance_first.get(i + 1).copied().unwrap_or(geo.material.len() as u32);
            objects.extend((*range..end).map(|t| [i as u32, geo.material[t as usize]]));
        }
        let desc = BufferDesc::new("edges.tri_objects", 0, BufferUsage::STORAGE, MemoryLocation::GpuOnly);
        let objects = self.gpu.create_buffer_with_data(&desc, &objects)?;
        let pipeline = self.gpu.create_compute_pipeline(&ComputePipelineDesc {
            name: &format!("edge_ids.{}", self.backend),
            spirv: shaders::edge_ids(self.backend),
            push_constant_size: 16,
            specialization: &[],
        })?;
        Ok(EdgePass { pipeline, objects })
    }
}
