#version 460
// The mask of selective supersampling: a pixel of the one-ray-per-pixel frame is flagged where
// the contrast of docs/ALGORITHM.md §2 over its eight neighbours (the four opposite pairs of the square
// grid, on display colours) is at least the mask threshold; flagged pixels are appended to the
// list the supersample trace follows (one atomic a subgroup), and the dispatch arguments are set
// for sample_count samples a pixel (args[0]) and for one thread a pixel (args[1], the combine).
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "common.glsl"
#include "post.glsl"
#include "lattice.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { PostPush pc; };
layout(set = 0, binding = 0, r32ui) uniform readonly uimage2D screen_display;
layout(std430, set = 0, binding = 1) writeonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 2) buffer Args { DispatchArgs args[2]; };

vec3 disp(ivec2 p) {
    return unpack_display(imageLoad(screen_display, p).r, pc.bgra != 0u);
}

// Dispatch arguments for `items` invocations of 64, within maxComputeWorkGroupCount[0] (monotone
// in `items`, so the largest any subgroup writes is the final one).
void grow(uint slot, uint items) {
    uint groups = (items + 63u) / 64u;
    atomicMax(args[slot].x, min(groups, pc.max_groups_x));
    atomicMax(args[slot].y, (groups + pc.max_groups_x - 1u) / pc.max_groups_x);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    bool flagged = false;
    if (inside_level(p, pc.screen)) {
        vec3 fc = disp(p);
        float sum = 0.0;
        uint pairs = 0u;
        for (int k = 0; k < 4; k++) {
            ivec2 a, b;
            neighbour_pair(false, p, k, a, b);
            if (!inside_level(a, pc.screen) || !inside_level(b, pc.screen)) continue;
            vec3 d = abs(fc - 0.5 * (disp(a) + disp(b)));
            sum += d.x + d.y + d.z;
            pairs++;
        }
        float contrast = pairs == 0u ? 0.0 : sum / float(pairs);
        flagged = contrast >= pc.param;
    }
    uvec4 ballot = subgroupBallot(flagged);
    uint count = subgroupBallotBitCount(ballot);
    uint base = 0u;
    if (subgroupElect() && count > 0u) {
        base = atomicAdd(args[1].count, count);
        atomicAdd(args[0].count, count * pc.sample_count);
        grow(0u, (base + count) * pc.sample_count);
        grow(1u, base + count);
    }
    base = subgroupBroadcastFirst(base);
    if (flagged) list[base + subgroupBallotExclusiveBitCount(ballot)] = uint(p.x) | (uint(p.y) << 16);
}
