//! Every host struct shared with GLSL has the size and member offsets GLSL gives it: the offsets
//! and array strides are read out of the SPIR-V that glslang produced for shaders/layout_probe.comp.

use std::collections::HashMap;
use std::mem::{offset_of, size_of};
use trisample::layout::*;

/// Struct layouts in a SPIR-V module: name → (member name → offset), and name → array stride.
struct Reflection {
    offsets: HashMap<String, HashMap<String, u32>>,
    strides: HashMap<String, u32>,
}

fn read_string(words: &[u32]) -> String {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

fn reflect(spirv: &[u8]) -> Reflection {
    const OP_NAME: u32 = 5;
    const OP_MEMBER_NAME: u32 = 6;
    const OP_TYPE_ARRAY: u32 = 28;
    const OP_TYPE_RUNTIME_ARRAY: u32 = 29;
    const OP_DECORATE: u32 = 71;
    const OP_MEMBER_DECORATE: u32 = 72;
    const DECORATION_ARRAY_STRIDE: u32 = 6;
    const DECORATION_OFFSET: u32 = 35;
    let words: Vec<u32> = bytemuck::pod_collect_to_vec(spirv);
    assert_eq!(words[0], 0x0723_0203, "not SPIR-V");
    let mut names: HashMap<u32, String> = HashMap::new();
    let mut member_names: HashMap<(u32, u32), String> = HashMap::new();
    let mut member_offsets: Vec<(u32, u32, u32)> = Vec::new();
    let mut array_element: HashMap<u32, u32> = HashMap::new();
    let mut array_stride: HashMap<u32, u32> = HashMap::new();
    let mut i = 5;
    while i < words.len() {
        let count = (words[i] >> 16) as usize;
        let op = words[i] & 0xffff;
        let ins = &words[i..i + count];
        match op {
            OP_NAME => {
                names.insert(ins[1], read_string(&ins[2..]));
            }
            OP_MEMBER_NAME => {
                member_names.insert((ins[1], ins[2]), read_string(&ins[3..]));
            }
            OP_MEMBER_DECORATE if ins[3] == DECORATION_OFFSET => member_offsets.push((ins[1], ins[2], ins[4])),
            OP_DECORATE if ins[2] == DECORATION_ARRAY_STRIDE => {
                array_stride.insert(ins[1], ins[3]);
            }
            OP_TYPE_ARRAY | OP_TYPE_RUNTIME_ARRAY => {
                array_element.insert(ins[1], ins[2]);
            }
            _ => {}
        }
        i += count.max(1);
    }
    let mut offsets: HashMap<String, HashMap<String, u32>> = HashMap::new();
    for (ty, member, offset) in member_offsets {
        let (Some(sname), Some(mname)) = (names.get(&ty), member_names.get(&(ty, member))) else { continue };
        offsets.entry(sname.clone()).or_default().insert(mname.clone(), offset);
    }
    let mut strides = HashMap::new();
    for (array, element) in array_element {
        if let (Some(name), Some(stride)) = (names.get(&element), array_stride.get(&array)) {
            strides.insert(name.clone(), *stride);
        }
    }
    Reflection { offsets, strides }
}

macro_rules! check_layout {
    ($refl:expr, $glsl:literal, $rust:ty, [$($field:ident),+ $(,)?]) => {{
        let members = $refl.offsets.get($glsl).unwrap_or_else(|| panic!("struct {} not in the probe's SPIR-V", $glsl));
        let mut checked = 0;
        $(
            let glsl = members.get(stringify!($field)).unwrap_or_else(|| panic!("{}.{} missing in GLSL", $glsl, stringify!($field)));
            assert_eq!(offset_of!($rust, $field) as u32, *glsl, "{}.{} offset: Rust vs GLSL", $glsl, stringify!($field));
            checked += 1;
        )+
        assert_eq!(checked, members.len(), "{}: GLSL has members the Rust mirror does not check: {:?}", $glsl, members.keys());
        let stride = $refl.strides.get($glsl).unwrap_or_else(|| panic!("no array of {} in the probe", $glsl));
        assert_eq!(size_of::<$rust>() as u32, *stride, "{} size: Rust vs GLSL array stride", $glsl);
    }};
}

#[test]
fn host_structs_match_glsl() {
    let r = reflect(trisample::shaders::LAYOUT_PROBE);
    check_layout!(
        r,
        "FrameUniforms",
        FrameUniforms,
        [
            cam_eye,
            cam_right,
            cam_up,
            cam_forward,
            background,
            screen,
            max_bounces,
            light_samples,
            light_count,
            triangle_count,
            exposure,
            punctual_count
        ]
    );
    check_layout!(
        r,
        "Material",
        GpuMaterial,
        [
            base_color,
            emittance,
            roughness,
            reflectance,
            transparency,
            ior,
            alpha_mode,
            alpha_cutoff,
            normal_scale,
            occlusion_strength,
            base_color_tex,
            metal_rough_tex,
            normal_tex,
            occlusion_tex,
            emissive_tex
        ]
    );
    check_layout!(r, "TexRef", GpuTexRef, [row0, row1, slot, layer, tex_coord, lod_bias]);
    check_layout!(r, "TriVec4", GpuTriVec4, [v0, v1, v2]);
    check_layout!(r, "SkyGpu", SkyGpu, [zenith, horizon, ground, up]);
    check_layout!(r, "TriUv", GpuTriUv, [uv01, uv2_pad]);
    check_layout!(r, "Triangle", GpuTriangle, [p0, p1, p2]);
    check_layout!(r, "TriShading", GpuTriShading, [n0, n1, n2]);
    check_layout!(r, "Light", GpuLight, [triangle, area, cdf_start, cdf_end]);
    check_layout!(r, "BvhWideNode", BvhWideNode, [origin, scale_exp, q_lo, q_hi, child]);
    check_layout!(r, "PunctualLightGpu", PunctualLightGpu, [vector, kind, intensity, range]);
    check_layout!(
        r,
        "Counters",
        Counters,
        [rays_lo, rays_hi, samples, paths, node_visits_lo, node_visits_hi, triangle_tests_lo, triangle_tests_hi]
    );
    check_layout!(
        r,
        "TracePush",
        TracePush,
        [
            dims,
            spacing,
            pattern,
            origin,
            counter,
            mode,
            row0,
            rows,
            store_row0,
            output_kind,
            bgra,
            record_hits,
            write_radiance,
            cone_spacing,
            sample_count,
            write_geo,
            detail_spacing,
            write_prefiltered
        ]
    );
    check_layout!(r, "DispatchArgs", DispatchArgs, [x, y, z, count]);
    check_layout!(
        r,
        "PostPush",
        PostPush,
        [screen, source, scale, exposure, param, mode, sample_count, write_radiance, max_groups_x, bgra]
    );
    check_layout!(
        r,
        "SupportClass",
        GpuSupportClass,
        [taps01, taps23, weights, parent, has_coincident, coincident, row_taps, row_weights, empty, pad]
    );
    check_layout!(
        r,
        "DecidePush",
        DecidePush,
        [dims, tri, threshold, record_decisions, metric, spacing, history, origin, hysteresis, reach, fine_blocks]
    );
    check_layout!(r, "CoverPush", CoverPush, [dims, origin, spacing, tri, reach, history, fine_blocks]);
    check_layout!(
        r,
        "RefinePush",
        RefinePush,
        [
            fine_dims,
            coarse_dims,
            fine_origin,
            coarse_origin,
            fine_spacing,
            coarse_spacing,
            tri,
            rule,
            nested,
            row0,
            rows,
            store_row0,
            max_groups_x,
            table_base,
            fine_geo,
            lazy,
            fine_prefiltered,
            threshold
        ]
    );
    check_layout!(
        r,
        "TemporalPush",
        TemporalPush,
        [
            prev_eye,
            prev_right,
            prev_up,
            prev_forward,
            screen,
            history_valid,
            history_frames,
            exposure,
            bgra,
            mode,
            still
        ]
    );
    check_layout!(
        r,
        "ResolvePush",
        ResolvePush,
        [
            screen,
            fine,
            ss,
            tri,
            row0,
            rows,
            store_row0,
            exposure,
            bgra,
            write_radiance,
            coarse,
            lazy,
            nested,
            table_base,
            pattern
        ]
    );
}

#[test]
fn reflection_sees_a_wrong_offset() {
    // The reader itself must be able to fail: a vec3 followed by a float packs into 16 bytes, so
    // BvhWideNode.scale_exp is at 12, not at the 16 a naive "vec3 = 16 bytes" reading would give.
    let r = reflect(trisample::shaders::LAYOUT_PROBE);
    assert_eq!(r.offsets["BvhWideNode"]["scale_exp"], 12);
    assert_ne!(r.offsets["FrameUniforms"]["screen"], 0);
}
