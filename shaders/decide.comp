#version 460
// The decision pass over a coarse level (ALGORITHM.md §2): the contrast of each sample,
// d(c) = (1/P)·Σ_pairs ‖f(c) − (f(a)+f(b))/2‖₁ over the opposite pairs with a sample in the
// level (4 for quad, 3 for tri; a missing member stands in as c; none: d = 0), with f the tone-mapped display RGB; the sample is flagged when
// d ≥ τ, one bit a sample (the layout of traced bits, lattice.glsl; the frame clears them). A
// workgroup decides an 8×8 block from a shared-memory tile with a one-sample halo, so every
// colour is unpacked and tone-mapped once a workgroup rather than once a pair.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "tonemap.glsl"
#include "lattice.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { DecidePush pc; };
layout(set = 0, binding = 0, r32ui) uniform readonly uimage2D coarse_color;
layout(std430, set = 0, binding = 1) buffer Flags { uint flag_bits[]; };
// Captures only (record_decisions): (contrast bits, flag) of every sample; frames bind a dummy
// that is never written.
layout(std430, set = 0, binding = 2) writeonly buffer Decisions { uvec2 decisions[]; };

const int TILE = 10;
shared vec3 s_feature[TILE * TILE];

void main() {
    ivec2 origin = ivec2(gl_WorkGroupID.xy) * 8 - 1;
    for (uint k = gl_LocalInvocationIndex; k < uint(TILE * TILE); k += 64u) {
        ivec2 c = origin + ivec2(int(k) % TILE, int(k) / TILE);
        uint packed = inside_level(c, pc.dims) ? imageLoad(coarse_color, c).r : 0u;
        // Level colours are exposure-scaled already: the feature is their display colour.
        s_feature[k] = display_rgb(unpack_rgb9e5(packed), 1.0);
    }
    barrier();
    ivec2 c = ivec2(gl_GlobalInvocationID.xy);
    if (!inside_level(c, pc.dims)) return;
    bool tri = pc.tri != 0u;
    vec3 fc = s_feature[(c.y - origin.y) * TILE + c.x - origin.x];
    float sum = 0.0;
    uint pairs = 0u;
    int npairs = tri ? 3 : 4;
    for (int k = 0; k < npairs; k++) {
        ivec2 a, b;
        neighbour_pair(tri, c, k, a, b);
        bool in_a = inside_level(a, pc.dims), in_b = inside_level(b, pc.dims);
        if (!in_a && !in_b) continue;
        // A missing pair member stands in as the centre (the host twin's border rule).
        ivec2 ta = a - origin, tb = b - origin;
        vec3 fa = in_a ? s_feature[ta.y * TILE + ta.x] : fc;
        vec3 fb = in_b ? s_feature[tb.y * TILE + tb.x] : fc;
        vec3 d = abs(fc - 0.5 * (fa + fb));
        sum += d.x + d.y + d.z;
        pairs++;
    }
    float contrast = pairs == 0u ? 0.0 : sum / float(pairs);
    bool flag = contrast >= pc.threshold;
    if (flag) atomicOr(flag_bits[traced_word(c, pc.dims.x)], traced_bit(c));
    if (pc.record_decisions != 0u) {
        decisions[uint(c.y) * pc.dims.x + uint(c.x)] = uvec2(floatBitsToUint(contrast), flag ? 1u : 0u);
    }
}
