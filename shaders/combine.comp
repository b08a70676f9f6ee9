#version 460
// Selective supersampling's last step: each pixel the mask listed becomes the mean of its
// sample_count supersamples (stored exposure-scaled as pack.glsl packs a level, in list order), summed in the
// samples' order like the resolve's box, so a full mask equals full supersampling with the same
// pattern; pixels not listed keep their one ray.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "tonemap.glsl"

layout(local_size_x = 64) in;
layout(push_constant) uniform PushBlock { PostPush pc; };
layout(set = 0, binding = 0, rgba32f) uniform writeonly image2D screen_radiance;
layout(set = 0, binding = 1, r32ui) uniform writeonly uimage2D screen_display;
layout(std430, set = 0, binding = 2) readonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 3) readonly buffer Args { DispatchArgs args[2]; };
layout(std430, set = 0, binding = 4) readonly buffer Samples { uvec2 samples[]; };

void main() {
    uint entry = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * 64u + gl_LocalInvocationIndex;
    if (entry >= args[1].count) return;
    uint packed = list[entry];
    ivec2 p = ivec2(packed & 0xffffu, packed >> 16);
    vec3 sum = vec3(0.0);
    for (uint k = 0u; k < pc.sample_count; k++) {
        sum += unpack_level(samples[entry * pc.sample_count + k]);
    }
    vec3 exposed = sum / float(pc.sample_count);
    if (pc.write_radiance != 0u) imageStore(screen_radiance, p, vec4(exposed / pc.exposure, 1.0));
    imageStore(screen_display, p, uvec4(pack_display(display_rgb(exposed, 1.0), pc.bgra != 0u)));
}
