// The lattices of ALGORITHM.md §2 on the GPU: tri/quad neighbour pairs (the contrast metric's)
// and the layout of per-sample bits. A fine sample's interpolation support comes from a table
// the host derives (src/sampling/lattice.rs `support_table`, read by refine.comp). The host twin
// of all of it is src/sampling/lattice.rs, compared by tests.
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

#endif
