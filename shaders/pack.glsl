// Level colour: three IEEE half floats in a uvec2 (R | G << 16, B), an rg32ui texel or two words
// of a buffer. Each channel keeps its own exponent, so a channel much darker than the brightest
// (a yellow wall's blue) keeps 11 significant bits: 2⁻¹² relative rounding on every channel,
// where a shared exponent (RGB9E5, the format before) left a dark channel a few bits and an
// interpolated sample, rounded twice, a fraction of a display step off (docs/performance/
// quality.md). Level textures hold exposure-scaled radiance. Exact and portable: the conversion
// is integer and power-of-two arithmetic with ties to even written out, not the GPU's own
// float-to-half rounding (which the specification leaves open); src/sampling/pack.rs is the
// bit-exact host twin. Negative and NaN channels store 0, values above LEVEL_MAX saturate.
#ifndef TRISAMPLE_PACK_GLSL
#define TRISAMPLE_PACK_GLSL

const float LEVEL_MAX = 65504.0;   // the largest half float

float level_clamp(float v) {
    // NaN and negatives fail the comparison and become 0.
    return v > 0.0 ? min(v, LEVEL_MAX) : 0.0;
}

// The half-float bits of v in [0, LEVEL_MAX], rounded to nearest, ties to even: q, the value in
// units of its exponent's last place, has the implicit bit at 2^10; a q of 2^11 carries into the
// exponent by the addition. Below 2^-14 the units are 2^-24 (half subnormals, q < 2^10).
uint half_bits(float v) {
    int e = max(int((floatBitsToUint(v) >> 23) & 0xffu) - 127, -14);
    uint q = uint(roundEven(v * ldexp(1.0, 10 - e)));
    return (uint(e + 14) << 10) + q;
}

float half_value(uint h) {
    return unpackHalf2x16(h & 0xffffu).x;
}

uvec2 pack_level(vec3 rgb) {
    vec3 c = vec3(level_clamp(rgb.r), level_clamp(rgb.g), level_clamp(rgb.b));
    return uvec2(half_bits(c.r) | (half_bits(c.g) << 16), half_bits(c.b));
}

vec3 unpack_level(uvec2 v) {
    return vec3(half_value(v.x), half_value(v.x >> 16), half_value(v.y));
}

// The texture metric: a traced sample's texture detail (level_trace.comp), a half float in the
// high half of the second word, which the colour leaves free (unpack_level ignores it). Only
// traced samples of a decided level carry one; every other sample stores 0 there.
uvec2 with_detail(uvec2 packed, float detail) {
    return uvec2(packed.x, (packed.y & 0xffffu) | (half_bits(level_clamp(detail)) << 16));
}

float level_detail(uvec2 v) {
    return half_value(v.y >> 16);
}

// A sample's colour without its detail (a coarse sample reused at a finer level: its detail was
// measured at the coarse spacing).
uvec2 colour_only(uvec2 v) {
    return uvec2(v.x, v.y & 0xffffu);
}

// The display image: tone-mapped sRGB bytes in one uint, R in the low byte, or B there when the
// window's swapchain is BGRA (the copy to it moves bytes, not colours).
uint pack_display(vec3 display, bool bgra) {
    return packUnorm4x8(vec4(bgra ? display.bgr : display.rgb, 1.0));
}

#endif
