#version 460
// The refinement pass of a fine level, with the decision on the coarse level folded in
// (ALGORITHM.md §2). A workgroup is one 8×8 block of fine samples. It loads the coarse tile its
// samples read (REFINE_TILE², lattice.glsl) into shared memory once, unpacked and tone-mapped
// once; computes the contrast of the tile's interior coarse samples,
// d(c) = (1/P)·Σ_pairs ‖f(c) − (f(a)+f(b))/2‖₁ over the opposite pairs that exist (4 quad, 3 tri;
// none: d = 0), f the tone-mapped display RGB, and flags d ≥ τ; then gives each fine sample its
// fate: reused (nested lattice, coincident with a coarse sample), traced (its parent — or, with the
// support rule, any coarse sample it would be interpolated from — is flagged), or interpolated
// (bilinear for quad, barycentric in the coarse triangle for tri). The block's traced samples are
// appended to the trace list with one atomic for the workgroup, in the block's order, so the
// trace pass shoots spatially coherent rays.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "tonemap.glsl"
#include "lattice.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { RefinePush pc; };
layout(set = 0, binding = 0, r32ui) uniform readonly uimage2D coarse_color;
layout(set = 0, binding = 1, r32ui) uniform writeonly uimage2D fine_color;
layout(std430, set = 0, binding = 2) writeonly buffer Traced { uint traced_bits[]; };
layout(std430, set = 0, binding = 3) writeonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 4) buffer Args { DispatchArgs args; };
// Captures only (record_decisions): (contrast bits, flag) of every coarse sample, written by the
// one workgroup that owns it; frames bind a dummy that is never written.
layout(std430, set = 0, binding = 5) writeonly buffer Decisions { uvec2 decisions[]; };

const int TILE_CELLS = REFINE_TILE * REFINE_TILE;
shared uint s_packed[TILE_CELLS];
shared vec3 s_color[TILE_CELLS];
shared vec3 s_feature[TILE_CELLS];
shared uint s_flag[TILE_CELLS];
shared uint s_mask[2];
shared uint s_base;

ivec2 g_origin;

int cell(ivec2 c) {
    ivec2 t = c - g_origin;
    return t.y * REFINE_TILE + t.x;
}

void load_tile(uint lid) {
    for (uint k = lid; k < uint(TILE_CELLS); k += 64u) {
        ivec2 c = g_origin + ivec2(int(k) % REFINE_TILE, int(k) / REFINE_TILE);
        uint packed = inside_level(c, pc.coarse_dims) ? imageLoad(coarse_color, c).r : 0u;
        vec3 color = unpack_rgb9e5(packed);
        s_packed[k] = packed;
        s_color[k] = color;
        // Level colours are exposure-scaled already: the feature is their display colour.
        s_feature[k] = display_rgb(color, 1.0);
        s_flag[k] = 0u;
    }
}

// Contrast of coarse sample c (inside the level), from the tile.
float tile_contrast(ivec2 c) {
    bool tri = pc.tri != 0u;
    vec3 fc = s_feature[cell(c)];
    float sum = 0.0;
    uint pairs = 0u;
    int npairs = tri ? 3 : 4;
    for (int k = 0; k < npairs; k++) {
        ivec2 a, b;
        neighbour_pair(tri, c, k, a, b);
        if (!inside_level(a, pc.coarse_dims) || !inside_level(b, pc.coarse_dims)) continue;
        vec3 d = abs(fc - 0.5 * (s_feature[cell(a)] + s_feature[cell(b)]));
        sum += d.x + d.y + d.z;
        pairs++;
    }
    return pairs == 0u ? 0.0 : sum / float(pairs);
}

// The decision of interior cell (1 + lx, 1 + ly) of the tile.
void decide(uvec2 block) {
    ivec2 c = g_origin + 1 + ivec2(gl_LocalInvocationID.xy);
    if (!inside_level(c, pc.coarse_dims)) return;
    float d = tile_contrast(c);
    bool flag = d >= pc.threshold;
    s_flag[cell(c)] = flag ? 1u : 0u;
    bool owned = uint(c.x >> 2) == block.x && uint(c.y >> 2) == block.y;
    if (pc.record_decisions != 0u && owned) {
        decisions[uint(c.y) * pc.coarse_dims.x + uint(c.x)] = uvec2(floatBitsToUint(d), flag ? 1u : 0u);
    }
}

// What becomes of fine sample p: STATE_*; reused and interpolated samples get their value.
uint fate(ivec2 p, out uint packed) {
    packed = 0u;
    if (pc.nested != 0u) {
        ivec2 c = coincident_sample(p, pc);
        if (c.x >= 0) {
            packed = s_packed[cell(c)];
            return STATE_REUSED;
        }
    }
    Support sup = make_support(p, pc);
    bool trace_it = s_flag[cell(sup.tap[sup.parent])] != 0u;
    if (pc.rule == RULE_SUPPORT) {
        for (int k = 0; k < sup.count; k++) {
            if (sup.weight[k] > 0.0 && s_flag[cell(sup.tap[k])] != 0u) trace_it = true;
        }
    }
    if (trace_it) return STATE_TRACED;
    // No fused multiply-adds: the host twin (sampling/host.rs) sums in the same order, bit-equal.
    precise vec3 color = vec3(0.0);
    for (int k = 0; k < sup.count; k++) {
        color += sup.weight[k] * s_color[cell(sup.tap[k])];
    }
    packed = pack_rgb9e5(color);
    return STATE_INTERPOLATED;
}

void main() {
    uint lid = gl_LocalInvocationIndex;
    uvec2 block = uvec2(gl_WorkGroupID.x, (pc.row0 >> 3) + gl_WorkGroupID.y);
    ivec2 first = ivec2(block * 8u);
    g_origin = refine_tile_origin(first, pc);
    if (lid == 0u) {
        s_mask[0] = 0u;
        s_mask[1] = 0u;
    }
    load_tile(lid);
    barrier();
    decide(block);
    barrier();

    ivec2 p = first + ivec2(gl_LocalInvocationID.xy);
    bool in_level = inside_level(p, pc.fine_dims) && uint(p.y) < pc.row0 + pc.rows;
    uint state = STATE_INTERPOLATED;
    if (in_level) {
        uint packed;
        state = fate(p, packed);
        if (state == STATE_TRACED) {
            atomicOr(s_mask[lid >> 5], 1u << (lid & 31u));
        } else {
            imageStore(fine_color, ivec2(p.x, p.y - int(pc.store_row0)), uvec4(packed));
        }
    }
    barrier();

    // Bit lid of the block's 64 = the sample (lid mod 8, lid / 8): the block's traced-bit words.
    uint m0 = s_mask[0];
    uint m1 = s_mask[1];
    uint total = bitCount(m0) + bitCount(m1);
    if (lid == 0u) {
        uint w = traced_word(first, pc.fine_dims.x);
        traced_bits[w] = m0;
        traced_bits[w + 1u] = m1;
        uint base = 0u;
        if (total > 0u) {
            base = atomicAdd(args.count, total);
            // x·y workgroups of 64 cover the list; both are monotone in its length, so the
            // largest value any workgroup writes is the final one.
            uint groups = (base + total + 63u) / 64u;
            atomicMax(args.x, min(groups, pc.max_groups_x));
            atomicMax(args.y, (groups + pc.max_groups_x - 1u) / pc.max_groups_x);
        }
        s_base = base;
    }
    barrier();
    if (in_level && state == STATE_TRACED) {
        uint rank = lid < 32u ? bitCount(m0 & ((1u << lid) - 1u))
                              : bitCount(m0) + bitCount(m1 & ((1u << (lid - 32u)) - 1u));
        list[s_base + rank] = uint(p.x) | (uint(p.y) << 16);
    }
}
