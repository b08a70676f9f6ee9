#version 460
// Not run: compiled so tests/layout.rs can read, from the SPIR-V, the offsets and array strides
// that GLSL gives every host-shared struct of common.glsl under the layouts trisample uses them
// with (std140 uniforms, std430 storage buffers and push constants).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 1) in;
layout(std140, set = 0, binding = 0) uniform FrameProbe { FrameUniforms frame_probe[2]; };
layout(std430, set = 0, binding = 1) buffer MaterialProbe { Material material_probe[]; };
layout(std430, set = 0, binding = 2) buffer TriangleProbe { Triangle triangle_probe[]; };
layout(std430, set = 0, binding = 3) buffer ShadingProbe { TriShading shading_probe[]; };
layout(std430, set = 0, binding = 4) buffer LightProbe { Light light_probe[]; };
layout(std430, set = 0, binding = 6) buffer CounterProbe { Counters counter_probe[]; };
layout(std430, set = 0, binding = 7) buffer TracePushProbe { TracePush trace_push_probe[]; };
layout(std430, set = 0, binding = 9) buffer ResolvePushProbe { ResolvePush resolve_push_probe[]; };
layout(std430, set = 0, binding = 10) buffer ArgsProbe { DispatchArgs args_probe[]; };
layout(std430, set = 0, binding = 12) buffer RefineProbe { RefinePush refine_probe[]; };
layout(std430, set = 0, binding = 11) buffer DecideProbe { DecidePush decide_probe[]; };
layout(std430, set = 0, binding = 15) buffer SupportProbe { SupportClass support_probe[]; };
layout(std430, set = 0, binding = 16) buffer PostProbe { PostPush post_probe[]; };
layout(std430, set = 0, binding = 13) buffer PunctualProbe { PunctualLightGpu punctual_probe[]; };
layout(std430, set = 0, binding = 14) buffer TriUvProbe { TriUv tri_uv_probe[]; };
layout(std430, set = 0, binding = 17) buffer TexRefProbe { TexRef tex_ref_probe[]; };
layout(std430, set = 0, binding = 18) buffer TriVec4Probe { TriVec4 tri_vec4_probe[]; };
layout(std430, set = 0, binding = 19) buffer SkyProbe { SkyGpu sky_probe[]; };
layout(std430, set = 0, binding = 20) buffer TemporalProbe { TemporalPush temporal_probe[]; };
layout(std430, set = 0, binding = 21) buffer CoverProbe { CoverPush cover_probe[]; };
layout(std430, set = 0, binding = 5) buffer WideProbe { BvhWideNode wide_probe[]; };

// Shared memory as gpu/reflect.rs sizes it (std430 offsets in declaration order, bools 32-bit):
// 4 x 16 (a vec3 then a float), then a mat3 at 64 (48 bytes), a bool at 112, a vec2[3] at 120: 144.
struct SharedProbe { vec3 a; float b; };
shared SharedProbe shared_probe[4];
shared mat3 shared_mat;
shared bool shared_flag;
shared vec2 shared_pair[3];

void main() {
    shared_probe[gl_LocalInvocationIndex].b = shared_mat[2].z + float(shared_flag) + shared_pair[2].y;
    // Touch every block so none is optimised away.
    material_probe[0].ior = frame_probe[1].exposure + triangle_probe[0].p2.w + shading_probe[0].n2.w
        + light_probe[0].cdf_end + float(counter_probe[0].paths)
        + float(trace_push_probe[0].mode) + float(args_probe[0].count) + float(refine_probe[0].table_base) + float(support_probe[0].coincident.y) + float(post_probe[0].bgra) + decide_probe[0].origin.y + float(resolve_push_probe[0].write_radiance)
        + punctual_probe[0].range + tri_uv_probe[0].uv2_pad.w + material_probe[1].emissive_tex.lod_bias
        + tex_ref_probe[0].lod_bias + tri_vec4_probe[0].v2.w + sky_probe[0].up.w + float(temporal_probe[0].still)
        + float(cover_probe[0].fine_blocks.y) + wide_probe[0].origin.z + float(wide_probe[0].child.w)
        + shared_probe[1].a.x;
}
