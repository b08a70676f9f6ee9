// Setting a decision flag (decide.comp, cover.comp). Besides the sample's bit, a flagged coarse
// sample marks every 8×8 block of the finer level whose supports can reach it, one bit a block
// (block (bx, by) is bit by·blocks_x + bx): the inverse of sampling/lattice.rs `block_footprint`
// (4b − reach ≤ c ≤ 4b + 3 + reach, the level's last sample also standing for the clamped taps of
// the blocks past it). The refinement reads one bit a workgroup instead of searching the flags.
// The includer declares `flag_bits` and `block_bits` (uint[]).
#ifndef TRISAMPLE_FLAGS_GLSL
#define TRISAMPLE_FLAGS_GLSL

// The finer level's blocks [lo, hi] along one axis that coarse sample c (of n) is reached from.
ivec2 blocks_reaching(int c, int n, int reach, int blocks) {
    int below = c - 3 - reach;
    int lo = below <= 0 ? 0 : (below + 3) / 4;
    int hi = c == n - 1 ? blocks - 1 : min((c + reach) / 4, blocks - 1);
    return ivec2(lo, hi);
}

void set_flag(ivec2 c, uvec2 dims, int reach, uvec2 fine_blocks) {
    atomicOr(flag_bits[traced_word(c, dims.x)], traced_bit(c));
    ivec2 bx = blocks_reaching(c.x, int(dims.x), reach, int(fine_blocks.x));
    ivec2 by = blocks_reaching(c.y, int(dims.y), reach, int(fine_blocks.y));
    for (int y = by.x; y <= by.y; y++) {
        for (int x = bx.x; x <= bx.y; x++) {
            uint b = uint(y) * fine_blocks.x + uint(x);
            atomicOr(block_bits[b >> 5], 1u << (b & 31u));
        }
    }
}

// A flag no colour contrast set (lattice.glsl `forced_word`): the straddle rule traces every
// sample this flag reaches, whether or not its support's colours agree.
void set_forced(ivec2 c, uvec2 dims, int reach, uvec2 fine_blocks) {
    set_flag(c, dims, reach, fine_blocks);
    atomicOr(flag_bits[forced_word(c, dims)], traced_bit(c));
}

#endif
