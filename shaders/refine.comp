#version 460
// The refinement pass of a fine level's rows [row0, row0 + rows) (ALGORITHM.md §2): each sample
// is reused (nested lattice, coincident with a coarse sample), traced (its parent — or, with the
// support rule, any coarse sample it would be interpolated from — was flagged by the decision
// pass), or interpolated from the coarse level (bilinear for quad, barycentric in the coarse
// triangle for tri). Traced samples are appended to the trace list with one atomic a subgroup
// (a ballot ranks them), so the trace pass shoots rays of neighbouring samples together, and
// marked in the level's traced bits. No barrier: every invocation reads only the coarse level.
// Each sample's support comes from a table of its class (sampling/lattice.rs `support_table`):
// the float geometry of lattice.glsl once per class, not once per sample.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "common.glsl"
#include "pack.glsl"
#include "lattice.glsl"
#include "geometry.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { RefinePush pc; };
layout(set = 0, binding = 0, r32ui) uniform readonly uimage2D coarse_color;
layout(set = 0, binding = 1, r32ui) uniform writeonly uimage2D fine_color;
layout(std430, set = 0, binding = 2) readonly buffer Flags { uint flag_bits[]; };
layout(std430, set = 0, binding = 3) buffer Traced { uint traced_bits[]; };
layout(std430, set = 0, binding = 4) writeonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 5) buffer Args { DispatchArgs args; };
layout(std430, set = 0, binding = 6) readonly buffer SupportTable { SupportClass support_table[]; };
// fine_geo: the levels' packed first hits (geometry.glsl), where the fine level is decided from.
layout(set = 0, binding = 7, rg32ui) uniform readonly uimage2D coarse_geo;
layout(set = 0, binding = 8, rg32ui) uniform writeonly uimage2D fine_geo;

bool flagged(ivec2 c) {
    return (flag_bits[traced_word(c, pc.coarse_dims.x)] & traced_bit(c)) != 0u;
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
// with fine_geo, their first hit).
uint fate(ivec2 p, out uint packed, out uvec2 geo) {
    packed = 0u;
    geo = uvec2(GEO_MISS, 0u);
    SupportClass sc = support_table[pc.table_base + uint((p.x & 1) | ((p.y & 3) << 1))];
    ivec2 base = p >> 1;
    ivec2 last = ivec2(pc.coarse_dims) - 1;
    if (pc.nested != 0u && sc.has_coincident != 0) {
        ivec2 c = base + sc.coincident;
        if (all(greaterThanEqual(c, ivec2(0))) && all(lessThanEqual(c, last))) {
            packed = imageLoad(coarse_color, c).r;
            if (pc.fine_geo != 0u) geo = imageLoad(coarse_geo, c).rg;
            return STATE_REUSED;
        }
    }
    ivec2 tap[4] = ivec2[4](clamp(base + sc.taps01.xy, ivec2(0), last), clamp(base + sc.taps01.zw, ivec2(0), last),
                            clamp(base + sc.taps23.xy, ivec2(0), last), clamp(base + sc.taps23.zw, ivec2(0), last));
    vec4 weights = sc.weights;
    // Selects, not tap[sc.parent]: a dynamically indexed array becomes memory on some compilers.
    ivec2 parent = sc.parent == 0 ? tap[0] : sc.parent == 1 ? tap[1] : sc.parent == 2 ? tap[2] : tap[3];
    ivec4 rows = base.y + ivec4(sc.taps01.y, sc.taps01.w, sc.taps23.y, sc.taps23.w);
    if (pc.tri != 0u && (any(lessThan(rows, ivec4(0))) || any(greaterThan(rows, ivec4(last.y))))) {
        // The coarse triangle leaves the level's rows: linear along the nearest row.
        tap[0] = clamp(base + sc.row_taps.xy, ivec2(0), last);
        tap[1] = clamp(base + sc.row_taps.zw, ivec2(0), last);
        tap[2] = tap[0];
        tap[3] = tap[0];
        weights = vec4(sc.row_weights, 0.0, 0.0);
        parent = weights.y > weights.x ? tap[1] : tap[0];
    }
    bool trace_it = flagged(parent);
    if (pc.rule == RULE_SUPPORT) {
        for (int k = 0; k < 4; k++) {
            if (weights[k] > 0.0 && flagged(tap[k])) trace_it = true;
        }
    }
    if (trace_it) return STATE_TRACED;
    // No fused multiply-adds: the host twin (sampling/host.rs) sums in the same order, bit-equal
    // (a tap of weight 0, tri's fourth or one on a coarse row or column, adds exactly nothing, so
    // it is not loaded).
    precise vec3 color = vec3(0.0);
    for (int k = 0; k < 4; k++) {
        if (weights[k] > 0.0) color += weights[k] * unpack_rgb9e5(imageLoad(coarse_color, tap[k]).r);
    }
    packed = pack_rgb9e5(color);
    if (pc.fine_geo != 0u) geo = interpolated_geo(tap, weights, parent);
    return STATE_INTERPOLATED;
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.x, pc.row0 + gl_GlobalInvocationID.y);
    bool in_level = inside_level(p, pc.fine_dims) && gl_GlobalInvocationID.y < pc.rows;
    bool traced = false;
    if (in_level) {
        uint packed;
        uvec2 geo;
        traced = fate(p, packed, geo) == STATE_TRACED;
        if (traced) {
            atomicOr(traced_bits[traced_word(p, pc.fine_dims.x)], traced_bit(p));
        } else {
            imageStore(fine_color, ivec2(p.x, p.y - int(pc.store_row0)), uvec4(packed));
            if (pc.fine_geo != 0u) imageStore(fine_geo, p, uvec4(geo, 0u, 0u));
        }
    }
    uvec4 ballot = subgroupBallot(traced);
    uint count = subgroupBallotBitCount(ballot);
    uint base = 0u;
    if (subgroupElect() && count > 0u) {
        base = atomicAdd(args.count, count);
        // x·y workgroups of 64 cover the list; both are monotone in its length, so the largest
        // value any subgroup writes is the final one.
        uint groups = (base + count + 63u) / 64u;
        atomicMax(args.x, min(groups, pc.max_groups_x));
        atomicMax(args.y, (groups + pc.max_groups_x - 1u) / pc.max_groups_x);
    }
    base = subgroupBroadcastFirst(base);
    if (traced) list[base + subgroupBallotExclusiveBitCount(ballot)] = uint(p.x) | (uint(p.y) << 16);
}
