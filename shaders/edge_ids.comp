#version 460
// trisample: backend-variants
// The reference's edge pixels, for the missed-features figure: a pixel is an edge
// pixel when the primary rays of its factor × factor reference samples (the positions of the
// SSAA reference, (a + ½)/factor across the pixel) do not all hit the same object with the same
// material, or some hit and some miss. Primary rays only: no shading, no counters (shade.glsl is
// included for its bindings and for alpha_pass: an alpha-masked cut-out is not an object).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "trace_api.glsl"
#ifdef BACKEND_RAYQUERY
#include "trace_rayquery.glsl"
#else
#include "trace_bvh.glsl"
#endif
#include "shade.glsl"
#include "camera.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { uvec2 screen; uint factor; uint pad0; } pc;
// Per world triangle: the key of its (instance, material) pair (src/render/objects.rs).
layout(std430, set = 0, binding = 25) readonly buffer ObjectKeys { uint object_keys[]; };
layout(std430, set = 0, binding = 26) writeonly buffer Edges { uint edges[]; };

uint object_at(vec2 screen) {
    Hit h = trace(frame.cam_eye.xyz, camera_dir(screen), 1e30);
    return h.triangle == NO_HIT ? 0xffffffffu : object_keys[h.triangle];
}

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(p, pc.screen))) return;
    uint first = object_at(vec2(p) + 0.5 / float(pc.factor));
    bool edge = false;
    for (uint b = 0u; b < pc.factor && !edge; b++) {
        for (uint a = 0u; a < pc.factor && !edge; a++) {
            vec2 screen = vec2(p) + (vec2(a, b) + 0.5) / float(pc.factor);
            edge = object_at(screen) != first;
        }
    }
    edges[p.y * pc.screen.x + p.x] = edge ? 1u : 0u;
}
