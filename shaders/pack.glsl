// Compact level colour: RGB9E5, three 9-bit mantissas sharing one 5-bit exponent in a uint
// (the layout of VK_FORMAT_E5B9G9R9_UFLOAT_PACK32, packed by hand into an r32ui image so it works
// wherever storage images do). Level textures hold exposure-scaled radiance, so the 9-bit
// mantissa is relative to the brightest channel of what the tone curve will see. Exact and
// portable: the exponent comes from the float's bits, every scale is a power of two, rounding is
// floor(x + 0.5); src/sampling/pack.rs is the bit-exact host twin. Negative and NaN channels
// store 0, values above RGB9E5_MAX saturate.
#ifndef TRISAMPLE_PACK_GLSL
#define TRISAMPLE_PACK_GLSL

const float RGB9E5_MAX = 65408.0;   // (511 / 512) · 2^16
const int RGB9E5_BIAS = 15;
const int RGB9E5_MANTISSA = 9;

float rgb9e5_clamp(float v) {
    // NaN and negatives fail the comparison and become 0.
    return v > 0.0 ? min(v, RGB9E5_MAX) : 0.0;
}

uint pack_rgb9e5(vec3 rgb) {
    vec3 c = vec3(rgb9e5_clamp(rgb.r), rgb9e5_clamp(rgb.g), rgb9e5_clamp(rgb.b));
    float m = max(c.r, max(c.g, c.b));
    // floor(log2(m)) from the float's exponent bits (m >= 2^-16 is always normal here).
    int e = max(-RGB9E5_BIAS - 1, int((floatBitsToUint(m) >> 23) & 0xffu) - 127);
    int shared_e = e + 1 + RGB9E5_BIAS;
    float scale = ldexp(1.0, RGB9E5_BIAS + RGB9E5_MANTISSA - shared_e);
    if (floor(m * scale + 0.5) >= 512.0) {
        shared_e += 1;
        scale *= 0.5;
    }
    uvec3 q = uvec3(floor(c * scale + 0.5));
    return q.r | (q.g << 9) | (q.b << 18) | (uint(shared_e) << 27);
}

vec3 unpack_rgb9e5(uint v) {
    float scale = ldexp(1.0, int(v >> 27) - RGB9E5_BIAS - RGB9E5_MANTISSA);
    return vec3(float(v & 0x1ffu), float((v >> 9) & 0x1ffu), float((v >> 18) & 0x1ffu)) * scale;
}

// The display image: tone-mapped sRGB bytes in one uint, R in the low byte, or B there when the
// window's swapchain is BGRA (the copy to it moves bytes, not colours).
uint pack_display(vec3 display, bool bgra) {
    return packUnorm4x8(vec4(bgra ? display.bgr : display.rgb, 1.0));
}

#endif
