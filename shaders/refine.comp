#version 460
// The refinement pass of a fine level's rows [row0, row0 + rows) (docs/ALGORITHM.md §2): each sample
// is reused (nested lattice, coincident with a coarse sample), traced (its parent — or, with the
// support rule, any coarse sample it would be interpolated from — was flagged by the decision
// pass; with the straddle rule, as support where `straddled` holds), or interpolated from the
// coarse level (bilinear for quad, barycentric in the coarse triangle for tri). Traced samples are appended to the trace list with one atomic an 8×8 block
// (ballots rank them within it), so the trace pass shoots rays of neighbouring samples together,
// and marked in the level's traced bits. Each sample's support comes from a table of its class
// (support.glsl): the float geometry of lattice.glsl once per class, not once per sample. The
// finest level of a frame is lazy (pc.lazy): its untraced samples are neither computed nor
// stored here, the resolve computes them, so this pass only marks — and skips every block whose
// supports see no flag.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "common.glsl"
#include "pack.glsl"
#include "lattice.glsl"
#include "geometry.glsl"
#include "tonemap.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { RefinePush pc; };
layout(set = 0, binding = 0, rg32ui) uniform readonly uimage2D coarse_color;
layout(set = 0, binding = 1, rg32ui) uniform writeonly uimage2D fine_color;
layout(std430, set = 0, binding = 2) readonly buffer Flags { uint flag_bits[]; };
layout(std430, set = 0, binding = 3) buffer Traced { uint traced_bits[]; };
layout(std430, set = 0, binding = 4) writeonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 5) buffer Args { DispatchArgs args; };
layout(std430, set = 0, binding = 6) readonly buffer SupportTable { SupportClass support_table[]; };
// fine_geo: the levels' packed first hits (geometry.glsl), where the fine level is decided from.
layout(set = 0, binding = 7, rg32ui) uniform readonly uimage2D coarse_geo;
layout(set = 0, binding = 8, rg32ui) uniform writeonly uimage2D fine_geo;
// The blocks of this level a coarse flag reaches (flags.glsl).
layout(std430, set = 0, binding = 9) readonly buffer BlockBits { uint block_bits[]; };
// What interpolation reads: the coarse level's prefiltered colours (texture detail, nested), else
// coarse_color itself; and, where the fine level keeps them too (pc.fine_prefiltered), its own.
layout(set = 0, binding = 10, rg32ui) uniform readonly uimage2D coarse_prefiltered;
layout(set = 0, binding = 11, rg32ui) uniform writeonly uimage2D fine_prefiltered;

#include "support.glsl"

bool flagged(ivec2 c) {
    return (flag_bits[traced_word(c, pc.coarse_dims.x)] & traced_bit(c)) != 0u;
}

bool forced(ivec2 c) {
    return (flag_bits[forced_word(c, pc.coarse_dims)] & traced_bit(c)) != 0u;
}

// The straddle rule, for a sample the support rule would trace whose support is not flagged
// throughout (fate() traces those: detail finer than the coarse spacing, an aliased region, whose
// colours may agree by chance; host twin: oracles/refine.rs `straddled`): traced where a forced
// flag reaches it, or where its support's colours disagree: their range (summed over the display
// channels, decide.comp's feature) plus their largest texture detail (what a coarse sample's
// blurred colour does not show) at least τ. Elsewhere the edge that flagged a sample of its
// support lies in another cell, and interpolation across this one is as good as the support rule's
// trace.
bool straddled(FineSupport s) {
    vec3 lo = vec3(1e30), hi = vec3(-1e30);
    float detail = 0.0;
    for (int k = 0; k < 4; k++) {
        if (s.weights[k] > 0.0) {
            if (forced(s.tap[k])) return true;
            uvec2 packed = imageLoad(coarse_color, s.tap[k]).rg;
            vec3 f = display_rgb(unpack_level(packed), 1.0);
            lo = min(lo, f);
            hi = max(hi, f);
            detail = max(detail, level_detail(packed));
        }
    }
    vec3 range = hi - lo;
    return range.x + range.y + range.z + detail >= pc.threshold;
}

// The first hit an interpolated sample stands for: its parent's object and normal, and the
// inverse distance interpolated with the colour's weights when every tap shows that object (exact
// across a plane; host twin: sampling/geometry.rs `interpolate_geo`).
uvec2 interpolated_geo(ivec2 tap[4], vec4 weights, ivec2 parent) {
    uvec2 g = imageLoad(coarse_geo, parent).rg;
    if (g.x == GEO_MISS) return g;
    precise float w = 0.0;
    for (int k = 0; k < 4; k++) {
        if (weights[k] > 0.0) {
            uvec2 t = imageLoad(coarse_geo, tap[k]).rg;
            if (t.x != g.x) return g;
            w += weights[k] * geo_inv_distance(t);
        }
    }
    return uvec2(g.x, (g.y & 0xffffu) | (packHalf2x16(vec2(w, 0.0)) << 16));
}

// What becomes of fine sample p: STATE_*; reused and interpolated samples get their value (and,
// with fine_geo, their first hit; with fine_prefiltered, their prefiltered colour) unless the
// level is lazy (the resolve computes them). A sample of a block no flag reaches (may_trace
// false) is not traced, without testing the flags.
uint fate(ivec2 p, bool may_trace, out uvec2 packed, out uvec2 geo, out uvec2 prefiltered) {
    packed = uvec2(0u);
    geo = uvec2(GEO_MISS, 0u);
    prefiltered = uvec2(0u);
    FineSupport s = fine_support(p, pc.table_base, pc.coarse_dims, pc.tri != 0u, pc.nested != 0u);
    if (s.reused) {
        if (pc.lazy == 0u) packed = colour_only(imageLoad(coarse_color, s.at).rg);
        if (pc.fine_prefiltered != 0u) prefiltered = imageLoad(coarse_prefiltered, s.at).rg;
        if (pc.fine_geo != 0u) geo = imageLoad(coarse_geo, s.at).rg;
        return STATE_REUSED;
    }
    bool trace_it = may_trace && !s.empty && flagged(s.parent);
    // Whether every sample of the support is flagged (the straddle rule traces it then).
    bool every = true;
    if (may_trace && !s.empty && pc.rule != RULE_PARENT) {
        for (int k = 0; k < 4; k++) {
            if (s.weights[k] > 0.0) {
                bool f = flagged(s.tap[k]);
                trace_it = trace_it || f;
                every = every && f;
            }
        }
    }
    if (trace_it && pc.rule == RULE_STRADDLE) trace_it = every || straddled(s);
    if (trace_it) return STATE_TRACED;
    if (pc.lazy != 0u) return STATE_INTERPOLATED;
    packed = interpolate_support(s);
    prefiltered = packed;
    if (pc.fine_geo != 0u) geo = interpolated_geo(s.tap, s.weights, s.parent);
    return STATE_INTERPOLATED;
}

// No sample of a block is traced unless a coarse sample within its supports' reach is flagged
// (host twin: sampling/lattice.rs `block_footprint`); the decision marked those blocks as it
// flagged (flags.glsl). Where none is set the block only stores its values (no flag tests, no
// list), and a lazy level skips it whole.
bool block_flagged() {
    uint b = (pc.row0 / 8u + gl_WorkGroupID.y) * ((pc.fine_dims.x + 7u) / 8u) + gl_WorkGroupID.x;
    return (block_bits[b >> 5] & (1u << (b & 31u))) != 0u;
}

shared uint s_count, s_base;

void main() {
    bool may_trace = block_flagged();
    // Only the finest level is lazy, and it is never decided from (no fine_geo to write).
    if (pc.lazy != 0u && !may_trace) return;
    ivec2 p = ivec2(gl_GlobalInvocationID.x, pc.row0 + gl_GlobalInvocationID.y);
    bool in_level = inside_level(p, pc.fine_dims) && gl_GlobalInvocationID.y < pc.rows;
    bool traced = false;
    if (in_level) {
        uvec2 packed;
        uvec2 geo;
        uvec2 prefiltered;
        traced = fate(p, may_trace, packed, geo, prefiltered) == STATE_TRACED;
        if (traced) {
            atomicOr(traced_bits[traced_word(p, pc.fine_dims.x)], traced_bit(p));
        } else {
            if (pc.lazy == 0u) imageStore(fine_color, ivec2(p.x, p.y - int(pc.store_row0)), uvec4(packed, 0u, 0u));
            if (pc.fine_geo != 0u) imageStore(fine_geo, p, uvec4(geo, 0u, 0u));
            if (pc.fine_prefiltered != 0u) imageStore(fine_prefiltered, p, uvec4(prefiltered, 0u, 0u));
        }
    }
    // Uniform across the workgroup: a block without flags has nothing to list.
    if (!may_trace) return;
    // The block's traced samples go to the list together (one atomic a block): the trace then
    // shoots neighbouring rays side by side, whatever order the blocks ran in.
    if (gl_LocalInvocationIndex == 0u) s_count = 0u;
    barrier();
    uvec4 ballot = subgroupBallot(traced);
    uint count = subgroupBallotBitCount(ballot);
    uint offset = 0u;
    if (subgroupElect() && count > 0u) offset = atomicAdd(s_count, count);
    offset = subgroupBroadcastFirst(offset);
    barrier();
    if (gl_LocalInvocationIndex == 0u && s_count > 0u) {
        uint base = atomicAdd(args.count, s_count);
        s_base = base;
        // x·y workgroups of 64 cover the list; both are monotone in its length, so the largest
        // value any block writes is the final one.
        uint groups = (base + s_count + 63u) / 64u;
        atomicMax(args.x, min(groups, pc.max_groups_x));
        atomicMax(args.y, (groups + pc.max_groups_x - 1u) / pc.max_groups_x);
    }
    barrier();
    if (traced) list[s_base + offset + subgroupBallotExclusiveBitCount(ballot)] = uint(p.x) | (uint(p.y) << 16);
}
