#version 460
// Resolve (docs/ALGORITHM.md §2) of a strip of screen rows, tone map included: the finest level to
// the screen. A tri level is first mapped to the square grid (even rows copy; odd rows, shifted
// right by h/2, average the two samples either side of the square position, one-sided at the left
// edge), then an S×S box filter downsamples to the screen (an N-rooks 16 level: the mean of each
// pixel's 16 samples; N-rooks 8: of its 8, half its cells). Sums run in a fixed order so equal
// inputs give bit-equal outputs. Writes the screen's display colour (ACES, sRGB; tonemap.glsl)
// and, when the frame is asked for it, its linear radiance (level colours are exposure-scaled;
// the radiance is not). The finest level is lazy where it has a coarser one (pc.lazy): its image
// holds only the traced samples (its traced bits say which), and the others are computed here
// from the coarser level exactly as the refinement would have stored them (support.glsl).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "tonemap.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { ResolvePush pc; };
layout(set = 0, binding = 0, rg32ui) uniform readonly uimage2D fine_color;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D screen_radiance;
layout(set = 0, binding = 2, r32ui) uniform writeonly uimage2D screen_display;
layout(set = 0, binding = 3, rg32ui) uniform readonly uimage2D coarse_color;
layout(std430, set = 0, binding = 4) readonly buffer Traced { uint traced_bits[]; };
layout(std430, set = 0, binding = 5) readonly buffer SupportTable { SupportClass support_table[]; };
// What the lazy finest level interpolates: the coarser level's prefiltered colours (texture
// detail, nested), else coarse_color itself.
layout(set = 0, binding = 6, rg32ui) uniform readonly uimage2D coarse_prefiltered;

#include "lattice.glsl"
#include "support.glsl"

// The traced-bit word last read (a pixel's S×S samples mostly share one): index and bits.
uint bits_index = ~0u, bits = 0u;

vec3 fine_sample(int i, int j) {
    ivec2 p = ivec2(i, j);
    uint w = traced_word(p, pc.fine.x);
    if (pc.lazy != 0u && w != bits_index) {
        bits_index = w;
        bits = traced_bits[w];
    }
    if (pc.lazy != 0u && (bits & traced_bit(p)) == 0u) {
        FineSupport s = fine_support(p, pc.table_base, pc.coarse, pc.tri != 0u, pc.nested != 0u);
        return unpack_level(untraced_value(s));
    }
    return unpack_level(imageLoad(fine_color, ivec2(i, j - int(pc.store_row0))).rg);
}

void write_pixel(uvec2 p, vec3 exposed) {
    if (pc.write_radiance != 0u) imageStore(screen_radiance, ivec2(p), vec4(exposed / pc.exposure, 1.0));
    imageStore(screen_display, ivec2(p), uvec4(pack_display(display_rgb(exposed, 1.0), pc.bgra != 0u)));
}

// An N-rooks 16 pixel: its 16 samples summed in the pattern's order, as selective
// supersampling sums them (combine.comp), so τ = 0 is bit-equal to it.
vec3 nrooks16_sum(uvec2 p) {
    vec3 sum = vec3(0.0);
    for (uint k = 0u; k < 16u; k++) {
        uvec2 cell = nrooks16_cell(k);
        sum += fine_sample(int(p.x * 4u + cell.x), int(p.y * 4u + cell.y));
    }
    return sum;
}

// An N-rooks 8 pixel: its 8 samples (half its 4×4 cells) summed in the pattern's order, as
// selective supersampling sums them.
vec3 nrooks8_sum(uvec2 p) {
    vec3 sum = vec3(0.0);
    for (uint k = 0u; k < 8u; k++) {
        uvec2 cell = nrooks8_cell(k);
        sum += fine_sample(int(p.x * 4u + cell.x), int(p.y * 4u + cell.y));
    }
    return sum;
}

void main() {
    uvec2 p = uvec2(gl_GlobalInvocationID.x, pc.row0 + gl_GlobalInvocationID.y);
    if (p.x >= pc.screen.x || p.y >= pc.screen.y || gl_GlobalInvocationID.y >= pc.rows) return;
    if (pc.pattern == PATTERN_NROOKS16) {
        write_pixel(p, nrooks16_sum(p) / 16.0);
        return;
    }
    if (pc.pattern == PATTERN_NROOKS8) {
        write_pixel(p, nrooks8_sum(p) / 8.0);
        return;
    }
    int s = int(pc.ss);
    vec3 sum = vec3(0.0);
    uint n = 0u;
    for (int b = 0; b < s; b++) {
        int j = int(p.y) * s + b;
        if (j >= int(pc.fine.y)) break;
        // An odd tri row maps to the square grid by averaging the samples either side of each
        // square position (sample i sits at (i + 1)·h, the square one at (i + ½)·h; one-sided at
        // the left edge): the sample on the left is carried from the step before, so each
        // finest sample is fetched once (a lazy level computes it).
        bool shifted = pc.pattern == PATTERN_TRI && (j & 1) == 1;
        int i0 = int(p.x) * s;
        vec3 left = shifted && i0 > 0 ? fine_sample(i0 - 1, j) : vec3(0.0);
        for (int a = 0; a < s; a++) {
            int i = i0 + a;
            if (i >= int(pc.fine.x)) break;
            vec3 c = fine_sample(i, j);
            sum += shifted && i > 0 ? 0.5 * (left + c) : c;
            left = c;
            n++;
        }
    }
    write_pixel(p, sum / float(max(n, 1u)));
}
