//! Traced bits of a refined level: one bit a sample, 64 an 8×8 block. Block (bx, by) owns words
//! 2·(by·blocks_x + bx) and the one after; sample (lx, ly) of the block is bit (ly mod 4)·8 + lx
//! of the block's word ly / 4. A refinement workgroup is one block and writes its words whole, no
//! atomics. Host twin of `traced_word` / `traced_bit` in shaders/lattice.glsl.

/// Blocks of 8 along an axis of `n` samples.
pub fn blocks(n: u32) -> u32 {
    n.div_ceil(8)
}

/// Words of traced bits of a `width`×`height` level.
pub fn words(width: u32, height: u32) -> u64 {
    2 * u64::from(blocks(width)) * u64::from(blocks(height))
}

/// Words of a coarse level's flags: two planes of `words` each, the decision flags, then the
/// forced ones, flags no colour contrast set (`forced_word` in shaders/lattice.glsl), which the
/// straddle rule always follows.
pub fn flag_words(width: u32, height: u32) -> u64 {
    2 * words(width, height)
}

/// Words of a block map over a `width`×`height` level: one bit an 8×8 block, block (bx, by) at
/// bit by·blocks_x + bx (shaders/flags.glsl).
pub fn block_words(width: u32, height: u32) -> u64 {
    (u64::from(blocks(width)) * u64::from(blocks(height))).div_ceil(32)
}

/// Whether block (bx, by) of a level `width` samples wide is set in a block map.
pub fn block_set(map: &[u32], bx: u32, by: u32, width: u32) -> bool {
    let b = by * blocks(width) + bx;
    map[(b / 32) as usize] & (1 << (b % 32)) != 0
}

/// The word and bit of sample (i, j) of a level `width` samples wide.
pub fn locate(i: u32, j: u32, width: u32) -> (usize, u32) {
    let block = (j / 8) * blocks(width) + i / 8;
    (2 * block as usize + ((j % 8) / 4) as usize, ((j % 4) * 8) | (i % 8))
}

/// Whether sample (i, j) is marked in `bits`.
pub fn traced(bits: &[u32], i: u32, j: u32, width: u32) -> bool {
    let (w, b) = locate(i, j, width);
    bits[w] & (1 << b) != 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sample_has_its_own_bit() {
        for (w, h) in [(1, 1), (7, 9), (16, 8), (33, 17)] {
            let mut seen = std::collections::HashSet::new();
            for j in 0..h {
                for i in 0..w {
                    let (word, bit) = locate(i, j, w);
                    assert!((word as u64) < words(w, h) && bit < 32);
                    assert!(seen.insert((word, bit)), "{w}x{h}: ({i}, {j}) shares a bit");
                }
            }
        }
    }
}
