//! The compact colour of level images, RGB9E5 (three 9-bit mantissas sharing a 5-bit exponent in
//! one u32; VK_FORMAT_E5B9G9R9_UFLOAT_PACK32's layout): the bit-exact host twin of
//! shaders/pack.glsl. Level images hold exposure-scaled radiance, so the mantissa is relative to
//! the brightest channel the tone curve sees: 2⁻¹⁰ relative rounding there, below one 8-bit
//! display step everywhere the display is not black (docs/PERFORMANCE.md, "Compact formats").

/// The largest storable value, (511 / 512) · 2¹⁶; larger values saturate.
pub const RGB9E5_MAX: f32 = 65408.0;
const BIAS: i32 = 15;
const MANTISSA: i32 = 9;

/// 2ⁿ exactly (n within the normal range).
fn pow2(n: i32) -> f32 {
    f32::from_bits(((n + 127) as u32) << 23)
}

fn clamp(v: f32) -> f32 {
    // NaN and negatives fail the comparison and store 0, as on the GPU.
    if v > 0.0 {
        v.min(RGB9E5_MAX)
    } else {
        0.0
    }
}

pub fn pack_rgb9e5(rgb: [f32; 3]) -> u32 {
    let c = rgb.map(clamp);
    let m = c[0].max(c[1]).max(c[2]);
    let e = (-BIAS - 1).max(((m.to_bits() >> 23) & 0xff) as i32 - 127);
    let mut shared = e + 1 + BIAS;
    let mut scale = pow2(BIAS + MANTISSA - shared);
    if (m * scale + 0.5).floor() >= 512.0 {
        shared += 1;
        scale *= 0.5;
    }
    let q = c.map(|v| (v * scale + 0.5).floor() as u32);
    q[0] | (q[1] << 9) | (q[2] << 18) | ((shared as u32) << 27)
}

pub fn unpack_rgb9e5(v: u32) -> [f32; 3] {
    let scale = pow2((v >> 27) as i32 - BIAS - MANTISSA);
    [v & 0x1ff, (v >> 9) & 0x1ff, (v >> 18) & 0x1ff].map(|q| q as f32 * scale)
}

/// A colour as a level image stores it (RGB, alpha 1).
pub fn quantize(rgba: [f32; 4]) -> [f32; 4] {
    let [r, g, b] = unpack_rgb9e5(pack_rgb9e5([rgba[0], rgba[1], rgba[2]]));
    [r, g, b, 1.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_within_half_a_mantissa_step_of_the_largest_channel() {
        let mut x = 0x1234_5678u32;
        for _ in 0..20000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let e = (x % 40) as i32 - 24;
            let v = [x & 0xff, (x >> 8) & 0xff, (x >> 16) & 0xff].map(|c| c as f32 / 255.0 * 2f32.powi(e));
            let back = unpack_rgb9e5(pack_rgb9e5(v));
            let m = v[0].max(v[1]).max(v[2]);
            for k in 0..3 {
                // Half a step of the 9-bit mantissa at the shared exponent (relative to m), or of
                // the smallest exponent's step 2⁻²⁴ below the format's range.
                assert!((back[k] - v[k]).abs() <= (m / 512.0).max(pow2(-25)), "{v:?} -> {back:?}");
            }
            assert_eq!(pack_rgb9e5(back), pack_rgb9e5(v), "stored values are fixed points");
        }
    }

    #[test]
    fn edges_of_the_range() {
        assert_eq!(unpack_rgb9e5(pack_rgb9e5([0.0; 3])), [0.0; 3]);
        assert_eq!(unpack_rgb9e5(pack_rgb9e5([f32::NAN, -1.0, f32::INFINITY])), [0.0, 0.0, RGB9E5_MAX]);
        assert_eq!(unpack_rgb9e5(pack_rgb9e5([1.0, 0.5, 0.25])), [1.0, 0.5, 0.25]);
        assert_eq!(unpack_rgb9e5(pack_rgb9e5([1e6; 3])), [RGB9E5_MAX; 3]);
    }
}
