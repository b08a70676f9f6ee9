// A fine sample's support in the coarser level (docs/ALGORITHM.md §2), from the table of its class
// (sampling/lattice.rs `support_table`, host twin `support_from_table`): the coarse sample it
// reuses on a nested lattice, else the taps and weights it is interpolated from and the parent
// the refinement rule tests. Shared by refine.comp (which decides and stores) and resolve.comp
// (which computes the finest level's untraced samples on the fly), so the two cannot differ.
// The includer declares `coarse_color` (rg32ui image, pack.glsl's level colour: what a reused
// sample takes), `coarse_prefiltered` (the same format: what interpolation reads, the coarse
// level's prefiltered colours or its colours again) and `support_table` (SupportClass[]).
#ifndef TRISAMPLE_SUPPORT_GLSL
#define TRISAMPLE_SUPPORT_GLSL

struct FineSupport {
    bool empty;       // the fine pattern holds no sample here (N-rooks 8): never traced
    bool reused;      // nested: the coarse sample `at` sits at the very position
    ivec2 at;
    ivec2 tap[4];
    vec4 weights;
    ivec2 parent;
};

FineSupport fine_support(ivec2 p, uint table_base, uvec2 coarse_dims, bool tri, bool nested) {
    FineSupport s;
    SupportClass sc = support_table[table_base + uint((p.x & 3) | ((p.y & 3) << 2))];
    ivec2 base = p >> 1;
    ivec2 last = ivec2(coarse_dims) - 1;
    s.empty = sc.empty != 0u;
    s.reused = false;
    s.at = base;
    if (nested && sc.has_coincident != 0) {
        ivec2 c = base + sc.coincident;
        if (all(greaterThanEqual(c, ivec2(0))) && all(lessThanEqual(c, last))) {
            s.reused = true;
            s.at = c;
            return s;
        }
    }
    s.tap = ivec2[4](clamp(base + sc.taps01.xy, ivec2(0), last), clamp(base + sc.taps01.zw, ivec2(0), last),
                     clamp(base + sc.taps23.xy, ivec2(0), last), clamp(base + sc.taps23.zw, ivec2(0), last));
    s.weights = sc.weights;
    // Selects, not tap[sc.parent]: a dynamically indexed array becomes memory on some compilers.
    s.parent = sc.parent == 0 ? s.tap[0] : sc.parent == 1 ? s.tap[1] : sc.parent == 2 ? s.tap[2] : s.tap[3];
    ivec4 rows = base.y + ivec4(sc.taps01.y, sc.taps01.w, sc.taps23.y, sc.taps23.w);
    if (tri && (any(lessThan(rows, ivec4(0))) || any(greaterThan(rows, ivec4(last.y))))) {
        // The coarse triangle leaves the level's rows: linear along the nearest row.
        s.tap[0] = clamp(base + sc.row_taps.xy, ivec2(0), last);
        s.tap[1] = clamp(base + sc.row_taps.zw, ivec2(0), last);
        s.tap[2] = s.tap[0];
        s.tap[3] = s.tap[0];
        s.weights = vec4(sc.row_weights, 0.0, 0.0);
        s.parent = s.weights.y > s.weights.x ? s.tap[1] : s.tap[0];
    }
    return s;
}

// The interpolated value as a level stores it (pack.glsl). No fused multiply-adds: the host twin
// (sampling/host.rs) sums in the same order, bit-equal (a tap of weight 0, tri's fourth or one
// on a coarse row or column, adds exactly nothing, so it is not loaded).
uvec2 interpolate_support(FineSupport s) {
    precise vec3 color = vec3(0.0);
    for (int k = 0; k < 4; k++) {
        if (s.weights[k] > 0.0) color += s.weights[k] * unpack_level(imageLoad(coarse_prefiltered, s.tap[k]).rg);
    }
    return pack_level(color);
}

// What the level stores for an untraced fine sample: the reused coarse value or the
// interpolated one.
uvec2 untraced_value(FineSupport s) {
    return s.reused ? colour_only(imageLoad(coarse_color, s.at).rg) : interpolate_support(s);
}

#endif
