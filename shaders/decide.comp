#version 460
// The decision pass over a coarse level (docs/ALGORITHM.md §2): the contrast of each sample,
// d(c) = (1/P)·Σ_pairs ‖f(c) − (f(a)+f(b))/2‖₁ over the opposite pairs with a sample in the
// level (4 for quad, 3 for tri; a missing member stands in as c; none: d = 0), with f the
// tone-mapped display RGB; the sample is flagged when d ≥ τ, one bit a sample (the layout of traced bits, lattice.glsl; the frame clears them). A
// workgroup decides an 8×8 block from a shared-memory tile with a one-sample halo, so every
// colour is unpacked and tone-mapped once a workgroup rather than once a pair. Geometry-aware
// metrics add the level's first hits: a geometric edge (geometry.glsl) between a
// sample and a pair counts as contrast 1. The texture metric adds each traced sample's texture
// detail (pack.glsl) to the colour contrast, taking the larger.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "tonemap.glsl"
#include "lattice.glsl"
#include "geometry.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { DecidePush pc; };
layout(set = 0, binding = 0, rg32ui) uniform readonly uimage2D coarse_color;
layout(std430, set = 0, binding = 1) buffer Flags { uint flag_bits[]; };
// Captures only (record_decisions): (contrast bits, flag) of every sample, the flag 0, 1, or 3
// where it is forced (no colour contrast set it); frames bind a dummy that is never written.
layout(std430, set = 0, binding = 2) writeonly buffer Decisions { uvec2 decisions[]; };
// METRIC_GEOMETRY / METRIC_BOTH: the level's packed first hits (geometry.glsl).
layout(set = 0, binding = 3, rg32ui) uniform readonly uimage2D coarse_geo;
// Temporal reuse (pc.history): frames of history at each screen pixel, 0 where it was rejected
// (temporal.comp, TEMPORAL_CHECK). A sample whose pixel lost its history is refined whatever its
// contrast: the rays go where reuse fails (disocclusion), as in adaptive temporal AA; one whose
// pixel's history is complete (pc.history frames, a still camera) is refined nowhere.
layout(set = 0, binding = 4, r32ui) uniform readonly uimage2D history_frames;

// Hysteresis (pc.hysteresis > 0): this level's flags on the frame before. A sample whose 3×3
// neighbourhood was flagged then stays flagged while its contrast is at least hysteresis·τ, so an
// edge moving across the lattice does not switch refinement on and off from frame to frame.
layout(std430, set = 0, binding = 5) readonly buffer FlagsBefore { uint flag_bits_before[]; };
// The finer level's blocks a flag reaches (flags.glsl).
layout(std430, set = 0, binding = 6) buffer BlockBits { uint block_bits[]; };

#include "flags.glsl"

bool flagged_nearby_before(ivec2 c) {
    for (int k = 0; k < 9; k++) {
        ivec2 n = c + ivec2(k % 3 - 1, k / 3 - 1);
        if (inside_level(n, pc.dims) && (flag_bits_before[traced_word(n, pc.dims.x)] & traced_bit(n)) != 0u) return true;
    }
    return false;
}

#include "history.glsl"

// Frames of history at sample c's pixel.
uint history_at(ivec2 c) {
    return history_frames_at(sample_position(uvec2(c), pc.spacing, pc.tri != 0u ? PATTERN_TRI : PATTERN_QUAD, pc.origin));
}

const int TILE = 10;
shared vec3 s_feature[TILE * TILE];
shared uvec2 s_geo[TILE * TILE];

void main() {
    // Geometry-aware metrics read the level's first hits.
    bool geometry = pc.metric == METRIC_GEOMETRY || pc.metric == METRIC_BOTH;
    ivec2 origin = ivec2(gl_WorkGroupID.xy) * 8 - 1;
    for (uint k = gl_LocalInvocationIndex; k < uint(TILE * TILE); k += 64u) {
        ivec2 c = origin + ivec2(int(k) % TILE, int(k) / TILE);
        uvec2 packed = inside_level(c, pc.dims) ? imageLoad(coarse_color, c).rg : uvec2(0u);
        // Level colours are exposure-scaled already: the feature is their display colour.
        s_feature[k] = display_rgb(unpack_level(packed), 1.0);
        if (geometry) s_geo[k] = inside_level(c, pc.dims) ? imageLoad(coarse_geo, c).rg : uvec2(GEO_MISS, 0u);
    }
    barrier();
    ivec2 c = ivec2(gl_GlobalInvocationID.xy);
    if (!inside_level(c, pc.dims)) return;
    bool tri = pc.tri != 0u;
    int tc = (c.y - origin.y) * TILE + c.x - origin.x;
    vec3 fc = s_feature[tc];
    float sum = 0.0;
    uint pairs = 0u;
    bool edge = false;
    int npairs = tri ? 3 : 4;
    for (int k = 0; k < npairs; k++) {
        ivec2 a, b;
        neighbour_pair(tri, c, k, a, b);
        bool in_a = inside_level(a, pc.dims), in_b = inside_level(b, pc.dims);
        if (!in_a && !in_b) continue;
        // A missing pair member stands in as the centre (the host twin's border rule).
        int ta = in_a ? (a.y - origin.y) * TILE + a.x - origin.x : tc;
        int tb = in_b ? (b.y - origin.y) * TILE + b.x - origin.x : tc;
        vec3 d = abs(fc - 0.5 * (s_feature[ta] + s_feature[tb]));
        sum += d.x + d.y + d.z;
        pairs++;
        if (geometry) edge = edge || geometric_edge(s_geo[tc], s_geo[ta], s_geo[tb]);
    }
    // Geometry: a geometric edge has contrast 1 (flagged for every τ <= 1; τ = inf flags
    // nothing), else 0; both: the larger of it and the colour contrast.
    float colour = pc.metric == METRIC_GEOMETRY || pairs == 0u ? 0.0 : sum / float(pairs);
    float contrast = edge ? max(colour, 1.0) : colour;
    // Texture: detail the level's spacing cannot interpolate (level_trace.comp) counts as
    // contrast, whatever the neighbours say.
    float detail = pc.metric == METRIC_TEXTURE ? level_detail(imageLoad(coarse_color, c).rg) : 0.0;
    contrast = max(contrast, detail);
    uint held = pc.history != 0u ? history_at(c) : 1u;
    // Rays only where history fails: a sample whose pixel lost its history is refined whatever
    // its contrast; one whose pixel's history is complete (a still camera) is not refined.
    bool flag = (contrast >= pc.threshold || held == 0u
        || (pc.hysteresis > 0.0 && contrast >= pc.hysteresis * pc.threshold && flagged_nearby_before(c)))
        && !(pc.history != 0u && held >= pc.history);
    // Forced (the straddle rule follows it whatever the support's colours): what no colour
    // contrast measured, a geometric edge, texture detail or lost history.
    bool forced = flag && (edge || detail >= pc.threshold || held == 0u);
    if (forced) set_forced(c, pc.dims, pc.reach, pc.fine_blocks);
    else if (flag) set_flag(c, pc.dims, pc.reach, pc.fine_blocks);
    if (pc.record_decisions != 0u) {
        decisions[uint(c.y) * pc.dims.x + uint(c.x)] = uvec2(floatBitsToUint(contrast), flag ? (forced ? 3u : 1u) : 0u);
    }
}
