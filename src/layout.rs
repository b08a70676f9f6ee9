//! Host mirrors of the structures in `shaders/common.glsl`. The GLSL header is the source of truth;
//! `tests/layout.rs` reads the offsets out of compiled SPIR-V and checks these against it.
//!
//! The integer codes (`#define NAME <n>u` in common.glsl: `ALPHA_*`, `TRI_*`, `TRACE_*`, ...)
//! and the specialisation-constant ids (`layout(constant_id = N) const ... NAME` in the shaders,
//! here `SPEC_NAME`) are not written here: build.rs generates them from the GLSL, with the lists
//! `DEFINES` and `SPEC_IDS`.

use bytemuck::{Pod, Zeroable};

include!(concat!(env!("OUT_DIR"), "/shader_contract.rs"));

/// Per-frame constants (std140 uniform buffer).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct FrameUniforms {
    pub cam_eye: [f32; 4],
    pub cam_right: [f32; 4],
    pub cam_up: [f32; 4],
    pub cam_forward: [f32; 4],
    pub background: [f32; 4],
    pub screen: [u32; 2],
    pub max_bounces: u32,
    pub light_samples: u32,
    pub light_count: u32,
    pub triangle_count: u32,
    pub exposure: f32,
    pub punctual_count: u32,
}

/// A material's use of a texture (`TexRef` in GLSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuTexRef {
    /// xyz: u' = row0 · (u, v, 1).
    pub row0: [f32; 4],
    /// xyz: v' = row1 · (u, v, 1).
    pub row1: [f32; 4],
    /// Texture array (binding 14 element), -1 for none.
    pub slot: i32,
    pub layer: i32,
    pub tex_coord: u32,
    /// ½·log2 |det| of the uv transform.
    pub lod_bias: f32,
}

impl GpuTexRef {
    /// No texture.
    pub const NONE: GpuTexRef = GpuTexRef {
        row0: [1.0, 0.0, 0.0, 0.0],
        row1: [0.0, 1.0, 0.0, 0.0],
        slot: -1,
        layer: 0,
        tex_coord: 0,
        lod_bias: 0.0,
    };
}

impl Default for GpuTexRef {
    fn default() -> Self {
        GpuTexRef::NONE
    }
}

/// A material on the GPU: the paper's five properties plus a base colour, and the maps that
/// feed them.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuMaterial {
    /// rgb albedo, a alpha.
    pub base_color: [f32; 4],
    /// rgb emitted radiance; a holds the bits of `MATERIAL_EMITS_BOTH_SIDES` or 0.
    pub emittance: [f32; 4],
    pub roughness: f32,
    pub reflectance: f32,
    pub transparency: f32,
    pub ior: f32,
    pub alpha_mode: u32,
    pub alpha_cutoff: f32,
    pub normal_scale: f32,
    pub occlusion_strength: f32,
    pub base_color_tex: GpuTexRef,
    pub metal_rough_tex: GpuTexRef,
    pub normal_tex: GpuTexRef,
    pub occlusion_tex: GpuTexRef,
    pub emissive_tex: GpuTexRef,
}

/// Three vec4 per world triangle: vertex colours or tangents (`TriVec4` in GLSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuTriVec4 {
    pub v0: [f32; 4],
    pub v1: [f32; 4],
    pub v2: [f32; 4],
}

/// The sky (`SkyGpu` in GLSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SkyGpu {
    pub zenith: [f32; 4],
    pub horizon: [f32; 4],
    pub ground: [f32; 4],
    /// xyz world up; w: 0 no sky, 1 a sky that lights, 2 one that is also the background.
    pub up: [f32; 4],
}

/// Texture coordinates of a world triangle's vertices (`TriUv` in GLSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuTriUv {
    /// uv of p0 (xy) and p1 (zw).
    pub uv01: [f32; 4],
    /// uv of p2 (xy); zw unused.
    pub uv2_pad: [f32; 4],
}

/// A world-space triangle (`Triangle` in GLSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuTriangle {
    pub p0: [f32; 4],
    pub p1: [f32; 4],
    pub p2: [f32; 4],
}

/// Vertex normals of a world triangle; `n0[3]` holds the material index's bits, `n1[3]` the
/// `TRI_*` flags' bits.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuTriShading {
    pub n0: [f32; 4],
    pub n1: [f32; 4],
    pub n2: [f32; 4],
}

/// An emissive triangle with its slice of the power CDF.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuLight {
    pub triangle: u32,
    pub area: f32,
    pub cdf_start: f32,
    pub cdf_end: f32,
}

/// A point or directional light (`PunctualLightGpu` in common.glsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PunctualLightGpu {
    pub vector: [f32; 3],
    pub kind: u32,
    pub intensity: [f32; 3],
    pub range: f32,
}

/// A node of the 4-wide BVH the compute back-end traverses (`BvhWideNode` in common.glsl;
/// encoding in src/accel/bvh/wide.rs, box compression in src/accel/bvh/quantize.rs).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BvhWideNode {
    /// Per axis, the least child plane: the origin of the 8-bit grid.
    pub origin: [f32; 3],
    /// Per axis (byte 0: x), the grid step's biased f32 exponent: the step is 2^(byte - 127).
    pub scale_exp: u32,
    /// Per axis (x, y, z; w unused), child k's lower plane in byte k, in steps from the origin.
    pub q_lo: [u32; 4],
    /// The same for the upper planes.
    pub q_hi: [u32; 4],
    /// The children's words.
    pub child: [u32; 4],
}

/// Counters of one pass, written with atomics on the GPU.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct Counters {
    pub rays_lo: u32,
    pub rays_hi: u32,
    pub samples: u32,
    pub paths: u32,
    /// Only with traversal counting (`Renderer::counting_traversal`), compute BVH only.
    pub node_visits_lo: u32,
    pub node_visits_hi: u32,
    pub triangle_tests_lo: u32,
    pub triangle_tests_hi: u32,
}

impl Counters {
    pub fn rays(&self) -> u64 {
        (u64::from(self.rays_hi) << 32) | u64::from(self.rays_lo)
    }

    pub fn node_visits(&self) -> u64 {
        (u64::from(self.node_visits_hi) << 32) | u64::from(self.node_visits_lo)
    }

    pub fn triangle_tests(&self) -> u64 {
        (u64::from(self.triangle_tests_hi) << 32) | u64::from(self.triangle_tests_lo)
    }
}

/// Push constants of a trace pass over one sample level.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct TracePush {
    pub dims: [u32; 2],
    pub spacing: f32,
    pub pattern: u32,
    pub origin: [f32; 2],
    pub counter: u32,
    pub mode: u32,
    pub row0: u32,
    pub rows: u32,
    pub store_row0: u32,
    pub output_kind: u32,
    pub bgra: u32,
    pub record_hits: u32,
    pub write_radiance: u32,
    pub cone_spacing: f32,
    pub sample_count: u32,
    pub write_geo: u32,
    pub detail_spacing: f32,
    pub write_prefiltered: u32,
}

/// The indirect dispatch of a level's trace pass and its sample-list length.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct DispatchArgs {
    pub x: u32,
    pub y: u32,
    pub z: u32,
    pub count: u32,
}

/// Push constants of the decision pass over a coarse level.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct DecidePush {
    pub dims: [u32; 2],
    pub tri: u32,
    pub threshold: f32,
    pub record_decisions: u32,
    pub metric: u32,
    pub spacing: f32,
    pub history: u32,
    pub origin: [f32; 2],
    pub hysteresis: f32,
    pub reach: i32,
    pub fine_blocks: [u32; 2],
}

/// Push constants of the coverage pass (`CoverPush` in common.glsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct CoverPush {
    pub dims: [u32; 2],
    pub origin: [f32; 2],
    pub spacing: f32,
    pub tri: u32,
    pub reach: i32,
    pub history: u32,
    pub fine_blocks: [u32; 2],
}

/// Push constants of the refinement pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct RefinePush {
    pub fine_dims: [u32; 2],
    pub coarse_dims: [u32; 2],
    pub fine_origin: [f32; 2],
    pub coarse_origin: [f32; 2],
    pub fine_spacing: f32,
    pub coarse_spacing: f32,
    pub tri: u32,
    pub rule: u32,
    pub nested: u32,
    pub row0: u32,
    pub rows: u32,
    pub store_row0: u32,
    pub max_groups_x: u32,
    pub table_base: u32,
    pub fine_geo: u32,
    pub lazy: u32,
    pub fine_prefiltered: u32,
    pub threshold: f32,
}

/// The support of one class of fine samples (`SupportClass` in common.glsl;
/// `sampling::lattice::SupportClass` on the host).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuSupportClass {
    pub taps01: [i32; 4],
    pub taps23: [i32; 4],
    pub weights: [f32; 4],
    pub parent: i32,
    pub has_coincident: i32,
    pub coincident: [i32; 2],
    pub row_taps: [i32; 4],
    pub row_weights: [f32; 2],
    /// 1: the fine level's pattern holds no sample in this class (N-rooks 8): never traced.
    pub empty: u32,
    pub pad: u32,
}

/// Push constants of the temporal pass (`TemporalPush` in common.glsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct TemporalPush {
    pub prev_eye: [f32; 4],
    pub prev_right: [f32; 4],
    pub prev_up: [f32; 4],
    pub prev_forward: [f32; 4],
    pub screen: [u32; 2],
    pub history_valid: u32,
    pub history_frames: u32,
    pub exposure: f32,
    pub bgra: u32,
    pub mode: u32,
    pub still: u32,
}

/// Push constants of the resolve pass (finest rows to screen rows, tone mapped).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ResolvePush {
    pub screen: [u32; 2],
    pub fine: [u32; 2],
    pub ss: u32,
    pub tri: u32,
    pub row0: u32,
    pub rows: u32,
    pub store_row0: u32,
    pub exposure: f32,
    pub bgra: u32,
    pub write_radiance: u32,
    pub coarse: [u32; 2],
    pub lazy: u32,
    pub nested: u32,
    pub table_base: u32,
    pub pattern: u32,
}

/// Push constants of the passes of the methods users pick instead (fxaa, upscale, sharpen,
/// reconstruct, mask, combine).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct PostPush {
    pub screen: [u32; 2],
    pub source: [u32; 2],
    pub scale: f32,
    pub exposure: f32,
    pub param: f32,
    pub mode: u32,
    pub sample_count: u32,
    pub write_radiance: u32,
    pub max_groups_x: u32,
    pub bgra: u32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    /// The ids are distinct, and the list is every `constant_id` line of the shaders (counted
    /// here without build.rs's parser).
    #[test]
    fn spec_ids_are_distinct_and_complete() {
        let ids: BTreeSet<u32> = SPEC_IDS.iter().map(|&(_, id)| id).collect();
        let names: BTreeSet<&str> = SPEC_IDS.iter().map(|&(name, _)| name).collect();
        assert_eq!(ids.len(), SPEC_IDS.len(), "{SPEC_IDS:?}");
        assert_eq!(names.len(), SPEC_IDS.len(), "{SPEC_IDS:?}");
        assert_eq!(SPEC_FEATURE_REFLECTION, 0);
        assert_eq!(SPEC_TEXTURE_ARRAYS, 10);

        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
        let mut declared = BTreeSet::new();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if !matches!(path.extension().and_then(|e| e.to_str()), Some("glsl" | "comp")) {
                continue;
            }
            let source = std::fs::read_to_string(&path).unwrap();
            for line in source.lines().map(str::trim).filter(|l| l.starts_with("layout") && l.contains("constant_id")) {
                let name = line.split_once(')').unwrap().1.split_whitespace().nth(2).unwrap();
                declared.insert(name.trim_end_matches([';', '=']).to_string());
            }
        }
        let generated: BTreeSet<String> = names.iter().map(|n| n.to_string()).collect();
        assert_eq!(generated, declared);
    }

    /// Every `#define NAME <integer>` of common.glsl is in `DEFINES` with its value, read here
    /// without build.rs's parser: a define it skipped would be missing.
    #[test]
    fn every_integer_define_of_common_glsl_is_generated() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/common.glsl");
        let source = std::fs::read_to_string(&path).unwrap();
        let mut seen = BTreeSet::new();
        for (n, line) in source.lines().enumerate() {
            let code = line.split("//").next().unwrap();
            let words: Vec<&str> = code.split_whitespace().collect();
            let ["#define", name, value] = words[..] else { continue };
            if !value.starts_with(|c: char| c.is_ascii_digit()) || value.contains('.') {
                continue;
            }
            let digits = value.trim_end_matches(['u', 'U']);
            let expected = match digits.strip_prefix("0x").or_else(|| digits.strip_prefix("0X")) {
                Some(hex) => u32::from_str_radix(hex, 16),
                None => digits.parse(),
            }
            .unwrap_or_else(|e| panic!("common.glsl:{}: {value}: {e}", n + 1));
            let generated = DEFINES.iter().find(|d| d.0 == name).map(|d| d.1);
            assert_eq!(generated, Some(expected), "common.glsl:{}: {name}", n + 1);
            seen.insert(name);
        }
        assert_eq!(seen.len(), DEFINES.len(), "DEFINES holds a define common.glsl does not: {DEFINES:?}");
        assert_eq!((TRACE_ALL, TRACE_PIXEL_HITS, SUPPORT_CLASSES), (0, 5, 16));
    }
}
