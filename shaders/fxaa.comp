#version 460
// FXAA, the post-process edge blend (T. Lottes, "FXAA", NVIDIA whitepaper 2009; the 3.11
// quality variant's steps), on the display image of a one-ray-per-pixel frame. For each pixel:
// local luma contrast over its four neighbours, and nothing is done below a relative threshold
// (flat regions stay exactly as traced); otherwise the edge is horizontal or vertical by the
// larger of two second-difference sums over the 3×3 neighbourhood, its other side is the
// neighbour across it with the steeper gradient, and the edge is followed both ways along the
// midline between the two rows (or columns) until its luma leaves the pair's average by a
// quarter of the gradient. The pixel then takes a blend towards the other side: more the closer
// it is to the edge's nearer end (where the luma there says the edge bends towards it), or the
// sub-pixel blend of the 3×3 neighbourhood's low-pass where that is larger. The same blend is
// applied to the linear radiance, so the HDR output follows the display.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "post.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { PostPush pc; };
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D pre_radiance;
layout(set = 0, binding = 1, r32ui) uniform readonly uimage2D pre_display;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D screen_radiance;
layout(set = 0, binding = 3, r32ui) uniform writeonly uimage2D screen_display;

// Edges below max(EDGE_MIN, EDGE_RELATIVE × local maximum) are left alone (Lottes' defaults).
const float EDGE_RELATIVE = 0.125;
const float EDGE_MIN = 0.0312;
const float SUBPIXEL = 0.75;
const int SEARCH_STEPS = 12;

ivec2 clamp_px(ivec2 p) {
    return clamp(p, ivec2(0), ivec2(pc.screen) - 1);
}

vec3 colour(ivec2 p) {
    return unpack_display(imageLoad(pre_display, clamp_px(p)).r, false);
}

float luma_at(ivec2 p) {
    return luma(colour(p));
}

void store(ivec2 p, vec3 display, vec3 radiance) {
    if (pc.write_radiance != 0u) imageStore(screen_radiance, p, vec4(radiance, 1.0));
    imageStore(screen_display, p, uvec4(pack_display(display, pc.bgra != 0u)));
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(p), pc.screen))) return;
    vec3 c = colour(p);
    vec3 rad = imageLoad(pre_radiance, p).rgb;
    float m = luma(c);
    float n = luma_at(p + ivec2(0, -1)), s = luma_at(p + ivec2(0, 1));
    float w = luma_at(p + ivec2(-1, 0)), e = luma_at(p + ivec2(1, 0));
    float hi = max(m, max(max(n, s), max(w, e)));
    float lo = min(m, min(min(n, s), min(w, e)));
    float range = hi - lo;
    if (range < max(EDGE_MIN, hi * EDGE_RELATIVE)) {
        store(p, c, rad);
        return;
    }
    float nw = luma_at(p + ivec2(-1, -1)), ne = luma_at(p + ivec2(1, -1));
    float sw = luma_at(p + ivec2(-1, 1)), se = luma_at(p + ivec2(1, 1));
    // Sub-pixel aliasing: how far the pixel is from its neighbourhood's low-pass.
    float lowpass = (2.0 * (n + s + w + e) + (nw + ne + sw + se)) / 12.0;
    float sub = clamp(abs(lowpass - m) / range, 0.0, 1.0);
    sub = smoothstep(0.0, 1.0, sub);
    float sub_blend = sub * sub * SUBPIXEL;
    // Horizontal edge (rows differ) or vertical.
    float horz = abs(nw + sw - 2.0 * w) + 2.0 * abs(n + s - 2.0 * m) + abs(ne + se - 2.0 * e);
    float vert = abs(nw + ne - 2.0 * n) + 2.0 * abs(w + e - 2.0 * m) + abs(sw + se - 2.0 * s);
    bool horizontal = horz >= vert;
    // The other side: the neighbour across the edge with the steeper gradient.
    float l1 = horizontal ? n : w, l2 = horizontal ? s : e;
    float g1 = abs(l1 - m), g2 = abs(l2 - m);
    bool negative = g1 >= g2;
    ivec2 across = horizontal ? ivec2(0, negative ? -1 : 1) : ivec2(negative ? -1 : 1, 0);
    float pair = 0.5 * (m + (negative ? l1 : l2));
    float gradient = 0.25 * max(g1, g2);
    ivec2 along = horizontal ? ivec2(1, 0) : ivec2(0, 1);
    // Walk both ways along the midline between the pixel's row and the other side's.
    int d_neg = SEARCH_STEPS, d_pos = SEARCH_STEPS;
    float end_neg = pair, end_pos = pair;
    for (int k = 1; k <= SEARCH_STEPS; k++) {
        ivec2 q = p - k * along;
        float v = 0.5 * (luma_at(q) + luma_at(q + across));
        if (abs(v - pair) >= gradient) {
            d_neg = k;
            end_neg = v;
            break;
        }
    }
    for (int k = 1; k <= SEARCH_STEPS; k++) {
        ivec2 q = p + k * along;
        float v = 0.5 * (luma_at(q) + luma_at(q + across));
        if (abs(v - pair) >= gradient) {
            d_pos = k;
            end_pos = v;
            break;
        }
    }
    // The pixel blends towards the other side only if the nearer end says the edge bends to it:
    // there the luma left the pair's average on the side opposite to the pixel's own.
    bool nearer_neg = d_neg < d_pos;
    float end = nearer_neg ? end_neg : end_pos;
    bool bends = (m - pair < 0.0) != (end - pair < 0.0);
    float dist = float(min(d_neg, d_pos));
    float span = float(d_neg + d_pos);
    float edge_blend = bends ? 0.5 - dist / span : 0.0;
    float f = max(edge_blend, sub_blend);
    ivec2 q = clamp_px(p + across);
    store(p, mix(c, colour(q), f), mix(rad, imageLoad(pre_radiance, q).rgb, f));
}
