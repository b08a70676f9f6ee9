//! The compute pipelines of a renderer, each made by the pass module that records with it
//! (`passes::MODULES`) and found by the kind of pass it is for. Their descriptor layouts come
//! from the SPIR-V (the GLSL declares each binding once); descriptor sets bind resources by name.

use super::pass::PassKind;
use crate::gpu::{ComputePipeline, ComputePipelineDesc, Gpu};
use crate::scene::ShadingFeatures;
use crate::shaders::Backend;
use anyhow::{bail, Context, Result};

/// What the pipelines are made for: one device, back-end and set of shading features.
pub(crate) struct PipelineContext<'a> {
    pub gpu: &'a Gpu,
    pub backend: Backend,
    pub features: &'a ShadingFeatures,
    /// The trace pass counts node visits and triangle tests (COUNT_TRAVERSAL in trace_api.glsl),
    /// for reporting, never for timing.
    pub count_traversal: bool,
}

impl PipelineContext<'_> {
    /// A pipeline of `spirv` whose push constants are a `P`.
    pub fn create<P>(&self, kind: PassKind, name: &str, spirv: &[u8], spec: &[(u32, u32)]) -> PipelineEntry {
        let push_constant_size = std::mem::size_of::<P>() as u32;
        let desc = ComputePipelineDesc { name, spirv, push_constant_size, specialization: spec };
        Ok((kind, self.gpu.create_compute_pipeline(&desc)?))
    }
}

/// A pipeline and the kind of pass it is for.
pub(crate) type PipelineEntry = Result<(PassKind, ComputePipeline)>;

/// Every pass module's pipelines, by kind.
pub(crate) struct Pipelines {
    by_kind: Vec<(PassKind, ComputePipeline)>,
}

impl Pipelines {
    pub fn new(entries: Vec<(PassKind, ComputePipeline)>) -> Result<Pipelines> {
        for (i, (kind, _)) in entries.iter().enumerate() {
            if entries[..i].iter().any(|(k, _)| k == kind) {
                bail!("two pipelines for the {kind:?} pass");
            }
        }
        Ok(Pipelines { by_kind: entries })
    }

    /// The pipeline of `kind`'s passes.
    pub fn get(&self, kind: PassKind) -> Result<&ComputePipeline> {
        let found = self.by_kind.iter().find(|(k, _)| *k == kind);
        found.map(|(_, p)| p).with_context(|| format!("no pipeline for the {kind:?} pass"))
    }
}
