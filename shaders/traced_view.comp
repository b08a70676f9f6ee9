#version 460
// The traced-samples view, a debug pass after the frame (src/render/passes/view.rs): each pixel
// of the finished display image in grey (its Rec. 709 luma), tinted towards red by the share of
// its S×S finest-level samples (an N-rooks 8 pixel's 8) whose traced bit is set, i.e. that were traced this frame rather
// than reused from the coarser level or interpolated. A tri level's row j holds its samples at
// the same (i / S, j / S) pixels as a quad one (the resolve's box), so both read alike.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "post.glsl"
#include "lattice.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
// screen: pixels; source: the finest level's samples; sample_count: S; mode: the finest level's
// PATTERN_* (N-rooks 8 counts only the cells that hold a sample); bgra: display byte order.
layout(push_constant) uniform PushBlock { PostPush pc; };
layout(set = 0, binding = 0, r32ui) uniform uimage2D screen_display;
layout(std430, set = 0, binding = 1) readonly buffer Traced { uint traced_bits[]; };

const vec3 TRACED_TINT = vec3(1.0, 0.1, 0.05);

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (p.x >= pc.screen.x || p.y >= pc.screen.y) return;
    int s = int(pc.sample_count);
    uint traced = 0u, n = 0u;
    for (int b = 0; b < s; b++) {
        for (int a = 0; a < s; a++) {
            ivec2 ij = ivec2(p) * s + ivec2(a, b);
            if (ij.x >= int(pc.source.x) || ij.y >= int(pc.source.y)) continue;
            if (pc.mode == PATTERN_NROOKS8 && nrooks8_sample(uvec2(ij & 3)) == 8u) continue;
            n++;
            if ((traced_bits[traced_word(ij, pc.source.x)] & traced_bit(ij)) != 0u) traced++;
        }
    }
    float share = float(traced) / float(max(n, 1u));
    vec3 c = unpack_display(imageLoad(screen_display, ivec2(p)).r, pc.bgra != 0u);
    float grey = 0.3 + 0.4 * dot(c, vec3(0.2126, 0.7152, 0.0722));
    vec3 shown = mix(vec3(grey), TRACED_TINT, 0.8 * share);
    imageStore(screen_display, ivec2(p), uvec4(pack_display(shown, pc.bgra != 0u)));
}
