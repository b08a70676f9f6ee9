// The lattices of docs/ALGORITHM.md §2 on the GPU: tri/quad neighbour pairs (the contrast metric's)
// and the layout of per-sample bits. A fine sample's interpolation support comes from a table
// the host derives (src/sampling/lattice.rs `support_table`, read by refine.comp). The host twin
// of all of it is src/sampling/lattice.rs, compared by tests.
#ifndef TRISAMPLE_LATTICE_GLSL
#define TRISAMPLE_LATTICE_GLSL

// Rotated-grid 4× pattern: offsets from the pixel centre in 1/16 pixel (the standard 4× MSAA
// positions), sample k = (i mod 2) + 2·(j mod 2) of the pixel.
const vec2 RGSS_OFFSETS[4] = vec2[4](vec2(-2.0, -6.0), vec2(6.0, -2.0), vec2(-6.0, 2.0), vec2(2.0, 6.0));

vec2 supersample_offset(uint k, uint n);

// The N-rooks 16 sample a finest level at S = 4 holds at cell (c, r) of its pixel's 4×4 cells:
// sample k sits in cell (k / 4, (k / 4 + k mod 4) mod 4) (g = 5: 5k = 4k + k), one a cell, so
// k = 4c + ((r − c) mod 4). Host twin: sampling/levels.rs `nrooks16_sample`.
uint nrooks16_sample(uvec2 cell) {
    return 4u * cell.x + ((cell.y - cell.x) & 3u);
}

// Its inverse: the cell of sample k (host twin `nrooks16_cell`).
uvec2 nrooks16_cell(uint k) {
    return uvec2(k >> 2, ((k >> 2) + (k & 3u)) & 3u);
}

// The cell of a pixel's 4×4 that N-rooks 8 sample k (g = 3) lies in: (k / 2, (3k mod 8) / 2), 8
// distinct cells, two in every row and column of cells (host twin: sampling/levels.rs).
uvec2 nrooks8_cell(uint k) {
    return uvec2(k >> 1, ((3u * k) & 7u) >> 1);
}

// The N-rooks 8 sample in cell c, or 8 where the cell holds none (host twin `nrooks8_sample`).
uint nrooks8_sample(uvec2 c) {
    for (uint k = 2u * c.x; k < 2u * c.x + 2u; k++) {
        if (all(equal(nrooks8_cell(k), c))) return k;
    }
    return 8u;
}

// Screen position (pixels, origin top-left) of sample (i, j) of a level with spacing h:
// quad x = (i + ½)·h, tri x = (i + ½ + ½·(j mod 2))·h; y = (j + ½)·h; plus the lattice origin.
// RGSS (h = ½): four samples per pixel at the rotated-grid offsets. N-rooks 16 (h = ¼): sample
// `nrooks16_sample` of the pixel, summed as selective supersampling sums it (bit-equal positions).
vec2 sample_position(uvec2 ij, float h, uint pattern, vec2 origin) {
    if (pattern == PATTERN_RGSS) {
        vec2 pixel_centre = vec2(ij / 2u) + 0.5;
        return origin + pixel_centre + RGSS_OFFSETS[(ij.x & 1u) + 2u * (ij.y & 1u)] / 16.0;
    }
    if (pattern == PATTERN_NROOKS16) {
        return origin + (vec2(ij / 4u) + 0.5) + supersample_offset(nrooks16_sample(ij & 3u), 16u);
    }
    // N-rooks 8 (h = ¼): sample `nrooks8_sample` of the pixel where its cell holds one; a cell
    // without keeps its centre (never traced nor resolved).
    if (pattern == PATTERN_NROOKS8 && nrooks8_sample(ij & 3u) < 8u) {
        return origin + (vec2(ij / 4u) + 0.5) + supersample_offset(nrooks8_sample(ij & 3u), 8u);
    }
    float shift = (pattern == PATTERN_TRI && (ij.y & 1u) == 1u) ? 0.5 : 0.0;
    return origin + vec2((float(ij.x) + 0.5 + shift) * h, (float(ij.y) + 0.5) * h);
}

// Supersample k of n of a pixel, as an offset from its centre: the rotated grid for n = 4 (the
// rgss method's positions, in its order), else an N-rooks pattern, the rank-1 lattice
// ((k + ½)/n, ((g·k mod n) + ½)/n) with g = 3 for n = 8 and g = 5 for n = 16 (one sample in every
// row and column of the n×n grid, the lattice's shortest vector 0.35 and 0.2 pixel).
vec2 supersample_offset(uint k, uint n) {
    if (n == 4u) return RGSS_OFFSETS[k] / 16.0;
    uint g = n == 8u ? 3u : 5u;
    return (vec2(float(k), float((g * k) % n)) + 0.5) / float(n) - 0.5;
}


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

// One bit a sample (traced bits of a refined level, decision flags of a coarse one), 64 a block of
// 8×8: block (bx, by) owns words 2·(by·blocks_x + bx) and the one after; sample (lx, ly) of the
// block is bit (ly mod 4)·8 + lx of the block's word ly / 4. src/sampling/bits.rs is the host
// twin.
uint traced_word(ivec2 ij, uint width) {
    uint blocks_x = (width + 7u) / 8u;
    return 2u * (uint(ij.y >> 3) * blocks_x + uint(ij.x >> 3)) + uint((ij.y & 7) >> 2);
}

uint traced_bit(ivec2 ij) {
    return 1u << uint(((ij.y & 3) << 3) | (ij.x & 7));
}

// A coarse level's flags hold two such planes (sampling/bits.rs `flag_words`): the decision
// flags, then the forced ones, flags no colour contrast set (coverage, lost history, a geometric
// edge, texture detail), which the straddle rule always follows.
uint forced_word(ivec2 ij, uvec2 dims) {
    return traced_word(ij, dims.x) + 2u * ((dims.x + 7u) / 8u) * ((dims.y + 7u) / 8u);
}

#endif
