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

pub const RESOLVE: &[u8] = spirv!("resolve");
pub const LAYOUT_PROBE: &[u8] = spirv!("layout_probe");
pub const DECIDE: &[u8] = spirv!("decide");
pub const COVER: &[u8] = spirv!("cover");
pub const FXAA: &[u8] = spirv!("fxaa");
pub const UPSCALE: &[u8] = spirv!("upscale");
pub const SHARPEN: &[u8] = spirv!("sharpen");
pub const RECONSTRUCT: &[u8] = spirv!("reconstruct");
pub const MASK: &[u8] = spirv!("mask");
pub const COMBINE: &[u8] = spirv!("combine");
pub const REFINE: &[u8] = spirv!("refine");
pub const TEMPORAL: &[u8] = spirv!("temporal");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::reflect_local_size;

    /// Every shader's workgroup fits what Vulkan guarantees every device (128 x 128 x 64, 128
    /// invocations), so none depends on a larger limit than lavapipe's; `Gpu` also checks each
    /// pipeline against its own device.
    #[test]
    fn every_workgroup_fits_the_guaranteed_limits() {
        let mut shaders: Vec<(&str, &[u8])> = vec![
            ("resolve", RESOLVE),
            ("layout_probe", LAYOUT_PROBE),
            ("decide", DECIDE),
            ("cover", COVER),
            ("fxaa", FXAA),
            ("upscale", UPSCALE),
            ("sharpen", SHARPEN),
            ("reconstruct", RECONSTRUCT),
            ("mask", MASK),
            ("combine", COMBINE),
            ("refine", REFINE),
            ("temporal", TEMPORAL),
        ];
        for b in [Backend::RayQuery, Backend::Bvh] {
            shaders.push(("level_trace", level_trace(b)));
            shaders.push(("edge_ids", edge_ids(b)));
        }
        for (name, spirv) in shaders {
            let [x, y, z] = reflect_local_size(spirv).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(x <= 128 && y <= 128 && z <= 64 && x * y * z <= 128 && x * y * z >= 1, "{name}: {x}x{y}x{z}");
        }
    }
}
