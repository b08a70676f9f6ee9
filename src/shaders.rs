//! The SPIR-V modules build.rs compiled from shaders/.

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
}
