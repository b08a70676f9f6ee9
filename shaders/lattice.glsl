// The lattices of ALGORITHM.md §2 on the GPU: tri/quad neighbour pairs, the contrast metric,
// and a fine sample's interpolation support (and parent) in the coarser level. The host twin is
// src/sampling/lattice.rs: same formulas, same order, compared by tests on random textures.
#ifndef TRISAMPLE_LATTICE_GLSL
#define TRISAMPLE_LATTICE_GLSL

// Opposite neighbour pair k of sample (i, j): quad (W,E), (N,S), (NW,SE), (NE,SW); tri (W,E),
// (NW,SE), (NE,SW) where odd rows sit half a spacing to the right.
void neighbour_pair(bool tri, ivec2 c, int k, out ivec2 a, out ivec2 b) {
    int i = c.x, j = c.y;
    if (!tri) {
        if (k == 0) { a = ivec2(i - 1, j); b = ivec2(i + 1, j); }
        else if (k == 1) { a = ivec2(i, j - 1); b = ivec2(i, j + 1); }
        else if (k == 2) { a = ivec2(i - 1, j - 1); b = ivec2(i + 1, j + 1); }
        else { a = ivec2(i + 1, j - 1); b = ivec2(i - 1, j + 1); }
        return;
    }
    int o = j & 1;
    if (k == 0) { a = ivec2(i - 1, j); b = ivec2(i + 1, j); }
    else if (k == 1) { a = ivec2(i - 1 + o, j - 1); b = ivec2(i + o, j + 1); }  // NW, SE
    else { a = ivec2(i + o, j - 1); b = ivec2(i - 1 + o, j + 1); }              // NE, SW
}

bool inside_level(ivec2 p, uvec2 dims) {
    return p.x >= 0 && p.y >= 0 && uint(p.x) < dims.x && uint(p.y) < dims.y;
}

// Support of a fine sample: up to four clamped coarse taps with weights, and the parent.
struct Support {
    ivec2 tap[4];
    float weight[4];
    int count;
    int parent;     // index into tap[] of the largest weight, the first on ties
};

ivec2 clamp_tap(ivec2 p, uvec2 dims) {
    return clamp(p, ivec2(0), ivec2(dims) - 1);
}

// Screen position of sample (i, j) of a lattice with spacing h and offset origin.
vec2 lattice_position(ivec2 ij, float h, bool tri, vec2 origin) {
    float shift = (tri && (ij.y & 1) == 1) ? 0.5 : 0.0;
    return vec2(origin.x + (float(ij.x) + 0.5 + shift) * h, origin.y + (float(ij.y) + 0.5) * h);
}

// The fine sample's position in the coarse level's index space, where coarse sample (I, J)
// sits at (I + ½·(J mod 2)·tri, J).
vec2 coarse_coords(ivec2 fine, RefinePush r) {
    vec2 p = lattice_position(fine, r.fine_spacing, r.tri != 0u, r.fine_origin);
    return (p - r.coarse_origin) / r.coarse_spacing - 0.5;
}

Support make_support(ivec2 fine, RefinePush r) {
    bool tri = r.tri != 0u;
    vec2 sv = coarse_coords(fine, r);
    float s = sv.x;
    float v = sv.y;
    float j0f = floor(v);
    float t = v - j0f;
    int j0 = int(j0f);
    Support sup;
    if (!tri) {
        float i0f = floor(s);
        float f = s - i0f;
        int i0 = int(i0f);
        sup.count = 4;
        sup.tap[0] = ivec2(i0, j0);         sup.weight[0] = (1.0 - f) * (1.0 - t);
        sup.tap[1] = ivec2(i0 + 1, j0);     sup.weight[1] = f * (1.0 - t);
        sup.tap[2] = ivec2(i0, j0 + 1);     sup.weight[2] = (1.0 - f) * t;
        sup.tap[3] = ivec2(i0 + 1, j0 + 1); sup.weight[3] = f * t;
    } else {
        // Rows j0 (A) and j0 + 1 (B); bm is the B vertex half-way between A0 and A1.
        float o0 = 0.5 * float(j0 & 1);
        float xa = s - o0;
        float a0f = floor(xa);
        float fa = xa - a0f;
        int a0 = int(a0f);
        int j1 = j0 + 1;
        int bm = ((j0 & 1) == 0) ? a0 : a0 + 1;
        sup.count = 3;
        sup.tap[3] = ivec2(0); sup.weight[3] = 0.0;
        if (fa < 0.5 * t) {
            sup.tap[0] = ivec2(a0, j0);     sup.weight[0] = 1.0 - t;
            sup.tap[1] = ivec2(bm - 1, j1); sup.weight[1] = 0.5 * t - fa;
            sup.tap[2] = ivec2(bm, j1);     sup.weight[2] = 0.5 * t + fa;
        } else if (fa > 1.0 - 0.5 * t) {
            float g = fa - 1.0;
            sup.tap[0] = ivec2(a0 + 1, j0); sup.weight[0] = 1.0 - t;
            sup.tap[1] = ivec2(bm, j1);     sup.weight[1] = 0.5 * t - g;
            sup.tap[2] = ivec2(bm + 1, j1); sup.weight[2] = 0.5 * t + g;
        } else {
            sup.tap[0] = ivec2(a0, j0);     sup.weight[0] = 1.0 - fa - 0.5 * t;
            sup.tap[1] = ivec2(a0 + 1, j0); sup.weight[1] = fa - 0.5 * t;
            sup.tap[2] = ivec2(bm, j1);     sup.weight[2] = t;
        }
    }
    sup.parent = 0;
    for (int k = 0; k < sup.count; k++) {
        sup.tap[k] = clamp_tap(sup.tap[k], r.coarse_dims);
        if (sup.weight[k] > sup.weight[sup.parent]) sup.parent = k;
    }
    return sup;
}

// Traced bits of a refined level: one bit a sample, 64 a block of 8×8; block (bx, by) owns words
// 2·(by·blocks_x + bx) and the one after, sample (lx, ly) of the block is bit (ly mod 4)·8 + lx of
// the block's word ly / 4. A refinement workgroup is one block, so it writes its two words whole.
// src/sampling/bits.rs is the host twin.
uint traced_word(ivec2 ij, uint width) {
    uint blocks_x = (width + 7u) / 8u;
    return 2u * (uint(ij.y >> 3) * blocks_x + uint(ij.x >> 3)) + uint((ij.y & 7) >> 2);
}

uint traced_bit(ivec2 ij) {
    return 1u << uint(((ij.y & 3) << 3) | (ij.x & 7));
}

// The coarse tile a refinement workgroup decides on: REFINE_TILE × REFINE_TILE coarse samples from
// this origin. Its interior cells 1..8 hold every support tap of the block's 8×8 fine samples and
// every coarse sample the block owns (I / 4 = bx, J / 4 = by); the ring 0 and 9 holds their
// contrast neighbours. src/sampling/lattice.rs `refine_tile_origin` is the host twin, tested to
// cover every tap at every border, lattice and pattern.
#define REFINE_TILE 10
ivec2 refine_tile_origin(ivec2 block_first_fine, RefinePush r) {
    vec2 cc = coarse_coords(block_first_fine, r);
    return ivec2(int(floor(cc.x)) - 3, int(floor(cc.y)) - 2);
}

// In a nested lattice, the coarse sample at exactly the fine sample's position (or -1).
ivec2 coincident_sample(ivec2 fine, RefinePush r) {
    bool tri = r.tri != 0u;
    vec2 sv = coarse_coords(fine, r);
    float s = sv.x;
    float v = sv.y;
    float jj = round(v);
    if (v != jj) return ivec2(-1);
    float shift = (tri && (int(jj) & 1) == 1) ? 0.5 : 0.0;
    float ii = s - shift;
    if (ii != round(ii)) return ivec2(-1);
    ivec2 c = ivec2(int(ii), int(jj));
    return inside_level(c, r.coarse_dims) ? c : ivec2(-1);
}

#endif
