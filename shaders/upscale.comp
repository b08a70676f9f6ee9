#version 460
// Upscaling a frame traced at 1/scale of the screen's resolution. Screen pixel (x, y) sits at
// source coordinates ((x + ½)/scale − ½, (y + ½)/scale − ½), source pixel centres at integers
// (the low-resolution trace puts its samples at (i + ½)·scale). The radiance is always bilinear.
// Mode 0 (bilinear): the display colour is the tone-mapped bilinear radiance, so at scale 1 the
// frame is the one-ray-per-pixel frame exactly. Mode 1 (edge): edge-adaptive spatial upsampling in
// the manner of FidelityFX Super Resolution 1's EASU, on the display colours (perceptual space):
// twelve taps (the 4×4 around the position without its corners) weighted by a Lanczos-2 kernel
// that is stretched along the local edge and narrowed across it, the edge's direction and
// strength taken from the luma gradients of the 2×2 nearest pixels (bilinearly blended), then
// clamped to the 2×2 nearest's range so it cannot ring. Its output goes to sharpen.comp (RCAS).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "tonemap.glsl"
#include "post.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { PostPush pc; };
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D pre_radiance;
layout(set = 0, binding = 1, r32ui) uniform readonly uimage2D pre_display;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D screen_radiance;
// Bilinear: the screen's display image; edge: the image sharpen.comp reads.
layout(set = 0, binding = 3, r32ui) uniform writeonly uimage2D out_display;

ivec2 clamp_src(ivec2 p) {
    return clamp(p, ivec2(0), ivec2(pc.source) - 1);
}

vec3 rad(ivec2 p) {
    return imageLoad(pre_radiance, clamp_src(p)).rgb;
}

vec3 disp(ivec2 p) {
    return unpack_display(imageLoad(pre_display, clamp_src(p)).r, false);
}

// Lanczos-2 of a squared distance: sinc(x)·sinc(x/2) for x < 2, 0 beyond.
float lanczos2(float x2) {
    if (x2 >= 4.0) return 0.0;
    float x = sqrt(x2);
    if (x < 1e-5) return 1.0;
    const float PI = 3.14159265358979;
    float a = PI * x;
    return (sin(a) / a) * (sin(0.5 * a) / (0.5 * a));
}

// Luma gradient at source pixel q (central differences).
vec2 gradient(ivec2 q) {
    float gx = luma(disp(q + ivec2(1, 0))) - luma(disp(q - ivec2(1, 0)));
    float gy = luma(disp(q + ivec2(0, 1))) - luma(disp(q - ivec2(0, 1)));
    return vec2(gx, gy);
}

vec3 easu(vec2 u) {
    ivec2 base = ivec2(floor(u));
    vec2 f = u - vec2(base);
    // Direction and strength from the 2×2 nearest, bilinearly blended.
    vec2 g = mix(mix(gradient(base), gradient(base + ivec2(1, 0)), f.x),
                 mix(gradient(base + ivec2(0, 1)), gradient(base + ivec2(1, 1)), f.x), f.y);
    float strength = clamp(length(g) * 2.0, 0.0, 1.0);
    vec2 across = dot(g, g) > 1e-12 ? normalize(g) : vec2(1.0, 0.0);
    vec2 along = vec2(-across.y, across.x);
    // Isotropic where flat; on an edge the kernel reaches √2 farther along it and a little less
    // across it.
    float stretch_along = 1.0 / (1.0 + (sqrt(2.0) - 1.0) * strength);
    float stretch_across = 1.0 + 0.25 * strength;
    vec3 sum = vec3(0.0);
    float wsum = 0.0;
    for (int j = -1; j <= 2; j++) {
        for (int i = -1; i <= 2; i++) {
            if ((i == -1 || i == 2) && (j == -1 || j == 2)) continue;  // the corners
            vec2 d = vec2(base + ivec2(i, j)) - u;
            float a = dot(d, across) * stretch_across;
            float b = dot(d, along) * stretch_along;
            float w = lanczos2(a * a + b * b);
            sum += w * disp(base + ivec2(i, j));
            wsum += w;
        }
    }
    vec3 c = sum / max(wsum, 1e-6);
    vec3 c00 = disp(base), c10 = disp(base + ivec2(1, 0)), c01 = disp(base + ivec2(0, 1)), c11 = disp(base + ivec2(1, 1));
    vec3 lo = min(min(c00, c10), min(c01, c11));
    vec3 hi = max(max(c00, c10), max(c01, c11));
    return clamp(c, lo, hi);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(p), pc.screen))) return;
    vec2 u = (vec2(p) + 0.5) / pc.scale - 0.5;
    ivec2 b = ivec2(floor(u));
    vec2 f = u - vec2(b);
    vec3 radiance = mix(mix(rad(b), rad(b + ivec2(1, 0)), f.x), mix(rad(b + ivec2(0, 1)), rad(b + ivec2(1, 1)), f.x), f.y);
    if (pc.write_radiance != 0u) imageStore(screen_radiance, p, vec4(radiance, 1.0));
    vec3 display = pc.mode == 0u ? display_rgb(radiance, pc.exposure) : easu(u);
    // The edge path's output is read by the sharpening pass, in R, G, B order.
    bool bgra = pc.mode == 0u && pc.bgra != 0u;
    imageStore(out_display, p, uvec4(pack_display(display, bgra)));
}
