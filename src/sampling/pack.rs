//! The colour of level images: three IEEE half floats in two u32 words (R | G << 16, B), the
//! bit-exact host twin of shaders/pack.glsl. Level images hold exposure-scaled radiance; each
//! channel keeps its own exponent, so every channel rounds to 2⁻¹² of itself wherever the display
//! is not black (docs/performance/frame-cost.md, "Compact formats"). The format before, RGB9E5,
//! shared one exponent: a channel much darker than the brightest kept a few bits, and an
//! interpolated sample, rounded twice, came back a fraction of a display step off.

/// The largest storable value (the largest half float); larger values saturate.
pub const LEVEL_MAX: f32 = 65504.0;

/// 2ⁿ exactly (n within the normal range).
fn pow2(n: i32) -> f32 {
    f32::from_bits(((n + 127) as u32) << 23)
}

fn clamp(v: f32) -> f32 {
    // NaN and negatives fail the comparison and store 0, as on the GPU.
    if v > 0.0 {
        v.min(LEVEL_MAX)
    } else {
        0.0
    }
}

/// The half-float bits of `v` in [0, LEVEL_MAX], to nearest, ties to even, as pack.glsl
/// computes them: the value in units of its exponent's last place (implicit bit at 2¹⁰; units
/// of 2⁻²⁴ below 2⁻¹⁴), added to the exponent so that a carry moves into it.
fn half_bits(v: f32) -> u32 {
    let e = (((v.to_bits() >> 23) & 0xff) as i32 - 127).max(-14);
    let q = (v * pow2(10 - e)).round_ties_even() as u32;
    (((e + 14) as u32) << 10) + q
}

/// The value of half-float bits (exact).
fn half_value(h: u32) -> f32 {
    let (e, m) = ((h >> 10) & 0x1f, (h & 0x3ff) as f32);
    match e {
        0 => m * pow2(-24),
        31 => f32::INFINITY,
        _ => (1024.0 + m) * pow2(e as i32 - 25),
    }
}

pub fn pack_level(rgb: [f32; 3]) -> [u32; 2] {
    let [r, g, b] = rgb.map(|v| half_bits(clamp(v)));
    [r | (g << 16), b]
}

pub fn unpack_level(v: [u32; 2]) -> [f32; 3] {
    [half_value(v[0] & 0xffff), half_value(v[0] >> 16), half_value(v[1] & 0xffff)]
}

/// The texture metric's detail a traced sample of a decided level carries in the high half of
/// its second word (pack.glsl `with_detail`); 0 for every other sample.
pub fn level_detail(v: [u32; 2]) -> f32 {
    half_value(v[1] >> 16)
}

/// A colour as a level image stores it (RGB, alpha 1).
pub fn quantize(rgba: [f32; 4]) -> [f32; 4] {
    let [r, g, b] = unpack_level(pack_level([rgba[0], rgba[1], rgba[2]]));
    [r, g, b, 1.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_rounds_to_half_a_last_place_of_itself() {
        let mut x = 0x1234_5678u32;
        for _ in 0..20000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let e = (x % 40) as i32 - 24;
            let v = [x & 0xff, (x >> 8) & 0xff, (x >> 16) & 0xff].map(|c| c as f32 / 255.0 * 2f32.powi(e));
            let back = unpack_level(pack_level(v));
            for k in 0..3 {
                // Half a last place: 2⁻¹¹ of the value's binade (2⁻¹² relative at worst), or of the
                // subnormal step 2⁻²⁴ below 2⁻¹⁴.
                let place = if v[k] >= pow2(-14) { pow2(v[k].log2().floor() as i32 - 10) } else { pow2(-24) };
                assert!((back[k] - v[k]).abs() <= 0.5 * place, "{v:?} -> {back:?}");
            }
            assert_eq!(pack_level(back), pack_level(v), "stored values are fixed points");
        }
    }

    #[test]
    fn the_bits_are_ieee_half_floats() {
        assert_eq!(pack_level([1.0, 0.5, 65504.0]), [0x3c00 | (0x3800 << 16), 0x7bff]);
        assert_eq!(pack_level([pow2(-24), pow2(-14), 0.0]), [0x0001 | (0x0400 << 16), 0]);
        // Ties to even: 1 + 2⁻¹¹ is halfway between 1 and 1 + 2⁻¹⁰, and rounds to 1; 1 + 3·2⁻¹¹
        // rounds up to 1 + 2·2⁻¹⁰; the largest value below 2 that rounds up carries into the
        // exponent.
        assert_eq!(
            pack_level([1.0 + pow2(-11), 1.0 + 3.0 * pow2(-11), 2.0 - pow2(-12)]),
            [0x3c00 | (0x3c02 << 16), 0x4000]
        );
    }

    #[test]
    fn edges_of_the_range() {
        assert_eq!(unpack_level(pack_level([0.0; 3])), [0.0; 3]);
        assert_eq!(unpack_level(pack_level([f32::NAN, -1.0, f32::INFINITY])), [0.0, 0.0, LEVEL_MAX]);
        assert_eq!(unpack_level(pack_level([1.0, 0.5, 0.25])), [1.0, 0.5, 0.25]);
        assert_eq!(unpack_level(pack_level([1e6; 3])), [LEVEL_MAX; 3]);
    }
}
