//! The SPIR-V modules build.rs compiled from shaders/.

use crate::gpu::{reflect, Reflection, StageResources};

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

/// The trace back-end a shader variant was compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// BLAS per mesh + TLAS, traced with VK_KHR_ray_query.
    RayQuery,
    /// CPU-built BVH traversed in the compute shader.
    Bvh,
}

impl Backend {
    pub fn name(self) -> &'static str {
        match self {
            Backend::RayQuery => "rayquery",
            Backend::Bvh => "bvh",
        }
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

pub fn level_trace(backend: Backend) -> &'static [u8] {
    match backend {
        Backend::RayQuery => spirv!("level_trace.rayquery"),
        Backend::Bvh => spirv!("level_trace.bvh"),
    }
}

pub fn edge_ids(backend: Backend) -> &'static [u8] {
    match backend {
        Backend::RayQuery => spirv!("edge_ids.rayquery"),
        Backend::Bvh => spirv!("edge_ids.bvh"),
    }
}

include!(concat!(env!("OUT_DIR"), "/shader_modules.rs"));

/// The most any one of the shaders `backend` runs asks of a compute stage, kind by kind (push
/// constants as their blocks declare them): what a device must allow for every pass to run on
/// that back-end (the other back-end's variants are left out: a device without ray queries never
/// makes the pipelines that bind an acceleration structure).
pub fn stage_needs(backend: Backend) -> anyhow::Result<StageResources> {
    let used = |s: &Reflection| StageResources::of_shader(&s.bindings, s.push_constant_bytes, s.shared_memory_bytes);
    Ok(reflect_run_by(backend)?.iter().fold(StageResources::default(), |most, s| most.max(used(s))))
}

/// The modules `backend` makes pipelines of: all but the other back-end's variants and the
/// layout probe (compiled for tests/layout.rs only).
fn run_by(backend: Backend) -> Vec<&'static (&'static str, &'static [u8])> {
    let other = match backend {
        Backend::RayQuery => Backend::Bvh,
        Backend::Bvh => Backend::RayQuery,
    };
    let other_variant = format!(".{}", other.name());
    ALL.iter().filter(|(name, _)| *name != "layout_probe" && !name.ends_with(&other_variant)).collect()
}

/// The subgroup operations the shaders `backend` runs use, together.
pub fn subgroup_needs(backend: Backend) -> anyhow::Result<ash::vk::SubgroupFeatureFlags> {
    Ok(reflect_run_by(backend)?
        .iter()
        .fold(ash::vk::SubgroupFeatureFlags::empty(), |ops, s| ops | s.subgroup_operations))
}

/// The reflections of the modules `backend` makes pipelines of.
fn reflect_run_by(backend: Backend) -> anyhow::Result<Vec<Reflection>> {
    run_by(backend)
        .iter()
        .map(|(name, spirv)| reflect(spirv).map_err(|e| e.context(format!("shader '{name}'"))))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::reflect_local_size;

    /// Every shader's workgroup fits what Vulkan guarantees every device (128 x 128 x 64, 128
    /// invocations), so none depends on a larger limit than lavapipe's; `Gpu` also checks each
    /// pipeline against its own device.
    #[test]
    fn every_workgroup_fits_the_guaranteed_limits() {
        // One module per .comp, two for a shader with back-end variants: every shader is in ALL.
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
        let expected: usize = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "comp"))
            .map(|p| if std::fs::read_to_string(p).unwrap().contains("// trisample: backend-variants") { 2 } else { 1 })
            .sum();
        assert_eq!(ALL.len(), expected, "build.rs compiled {} modules", ALL.len());
        for &(name, spirv) in ALL {
            let [x, y, z] = reflect_local_size(spirv).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(x <= 128 && y <= 128 && z <= 64 && x * y * z <= 128 && x * y * z >= 1, "{name}: {x}x{y}x{z}");
        }
    }

    /// Of a stage's limits, the shaders go past Vulkan's guarantees in storage buffers and storage
    /// images only (the scene's buffers, the level textures), which `Gpu` checks against each
    /// device; docs/BEST-PRACTICES.md states those needs as they are compiled.
    #[test]
    fn the_shaders_go_past_the_guarantees_only_where_the_docs_say() {
        let needs = stage_needs(Backend::RayQuery).unwrap().max(stage_needs(Backend::Bvh).unwrap());
        assert_eq!(stage_needs(Backend::Bvh).unwrap().acceleration_structures, 0, "the compute back-end binds none");
        let over = needs.exceeded(&StageResources::GUARANTEED);
        let is_storage = |o: &String| o.starts_with("storage buffers: ") || o.starts_with("storage images: ");
        assert!(over.iter().all(is_storage), "past the guarantees: {over:?}");
        let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/BEST-PRACTICES.md")).unwrap();
        let stated = over.join(", ");
        assert!(doc.contains(&stated), "docs/BEST-PRACTICES.md should state the shaders' needs as `{stated}`");
        for stated in
            [format!("{} descriptors in all", needs.resources), format!("{} bytes of push", needs.push_constant_bytes)]
        {
            assert!(doc.contains(&stated), "docs/BEST-PRACTICES.md should say `{stated}`");
        }
    }

    /// Of the optional subgroup operations, the shaders use ballot only (the compaction passes),
    /// which `Gpu` checks each device offers; docs/BEST-PRACTICES.md says so.
    #[test]
    fn the_shaders_use_basic_and_ballot_subgroup_operations_only() {
        use ash::vk::SubgroupFeatureFlags as F;
        let ops = |spirv| reflect(spirv).unwrap().subgroup_operations;
        let all = ALL.iter().fold(F::empty(), |all, (_, spirv)| all | ops(spirv));
        assert_eq!(all, F::BASIC | F::BALLOT);
        assert_eq!(ops(MASK), F::BASIC | F::BALLOT);
        assert_eq!(ops(RESOLVE), F::empty());
    }

    /// The decision pass's tile, sized from its SPIR-V as the device check sizes it: TILE² vec3
    /// features (a vec4's room each) and TILE² uvec2 geometry words, with TILE read from the GLSL.
    #[test]
    fn shared_memory_is_sized_from_the_spirv() {
        let src = include_str!("../shaders/decide.comp");
        let tile: u32 =
            src.split("const int TILE = ").nth(1).and_then(|r| r.split(';').next()).unwrap().parse().unwrap();
        let shared = |spirv| reflect(spirv).unwrap().shared_memory_bytes;
        assert_eq!(shared(DECIDE), tile * tile * (16 + 8));
        // counters.glsl's four uints, and nothing else, in the trace pass.
        assert_eq!(shared(level_trace(Backend::Bvh)), 16);
        // std430's rules on the layout probe's shared variables (its comment gives the offsets).
        assert_eq!(shared(LAYOUT_PROBE), 144);
    }
}
