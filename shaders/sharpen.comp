#version 460
// Robust contrast-adaptive sharpening, in the manner of FidelityFX Super Resolution 1's RCAS, of
// the edge upscaler's output (display colours): each pixel against its four neighbours,
//   out = (c + w·(n + s + e + w)) / (1 + 4·w),  w < 0 a negative lobe,
// where w is the most negative lobe that keeps every channel of the result inside [0, 1] given
// the five pixels' minimum and maximum (so it never clips or rings past its neighbourhood),
// limited to −3/16 and scaled by 2^(−sharpness).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "post.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { PostPush pc; };
layout(set = 0, binding = 0, r32ui) uniform readonly uimage2D in_display;
layout(set = 0, binding = 1, r32ui) uniform writeonly uimage2D screen_display;

const float LOBE_LIMIT = 0.1875;

vec3 at(ivec2 p) {
    return unpack_display(imageLoad(in_display, clamp(p, ivec2(0), ivec2(pc.screen) - 1)).r, false);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(p), pc.screen))) return;
    vec3 c = at(p);
    vec3 n = at(p + ivec2(0, -1)), s = at(p + ivec2(0, 1)), w = at(p + ivec2(-1, 0)), e = at(p + ivec2(1, 0));
    vec3 lo = min(min(min(n, s), min(w, e)), c);
    vec3 hi = max(max(max(n, s), max(w, e)), c);
    // Per channel, the lobe that brings the darkest neighbour sum to 0 or the brightest to 1.
    vec3 to_black = -lo / max(4.0 * hi, 1e-6);
    vec3 to_white = (1.0 - hi) / min(4.0 * lo - 4.0, -1e-6);
    vec3 lobe3 = max(to_black, to_white);
    float lobe = max(-LOBE_LIMIT, min(max(lobe3.r, max(lobe3.g, lobe3.b)), 0.0)) * exp2(-pc.param);
    vec3 out_c = (c + lobe * (n + s + w + e)) / (1.0 + 4.0 * lobe);
    imageStore(screen_display, p, uvec4(pack_display(clamp(out_c, 0.0, 1.0), pc.bgra != 0u)));
}
