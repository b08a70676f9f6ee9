#version 460
// Resolve (ALGORITHM.md §2) of a strip of screen rows, tone map included: the finest level to
// the screen. A tri level is first mapped to the square grid (even rows copy; odd rows, shifted
// right by h/2, average the two samples either side of the square position, one-sided at the left
// edge), then an S×S box filter downsamples to the screen. Sums run in a fixed order so equal
// inputs give bit-equal outputs. Writes the screen's display colour (ACES, sRGB; tonemap.glsl)
// and, when the frame is asked for it, its linear radiance (level colours are exposure-scaled;
// the radiance is not).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "tonemap.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { ResolvePush pc; };
layout(set = 0, binding = 0, r32ui) uniform readonly uimage2D fine_color;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D screen_radiance;
layout(set = 0, binding = 2, r32ui) uniform writeonly uimage2D screen_display;

vec3 fine_sample(int i, int j) {
    return unpack_rgb9e5(imageLoad(fine_color, ivec2(i, j - int(pc.store_row0))).r);
}

// The finest level's value at square-grid position (i, j).
vec3 square_sample(int i, int j) {
    vec3 c = fine_sample(i, j);
    if (pc.tri == 0u || (j & 1) == 0) return c;
    // Odd tri row: sample i sits at (i + 1)·h, sample i - 1 at i·h; the square one at (i + ½)·h.
    if (i == 0) return c;
    return 0.5 * (fine_sample(i - 1, j) + c);
}

void main() {
    uvec2 p = uvec2(gl_GlobalInvocationID.x, pc.row0 + gl_GlobalInvocationID.y);
    if (p.x >= pc.screen.x || p.y >= pc.screen.y || gl_GlobalInvocationID.y >= pc.rows) return;
    int s = int(pc.ss);
    vec3 sum = vec3(0.0);
    uint n = 0u;
    for (int b = 0; b < s; b++) {
        for (int a = 0; a < s; a++) {
            ivec2 q = ivec2(p) * s + ivec2(a, b);
            if (q.x < int(pc.fine.x) && q.y < int(pc.fine.y)) {
                sum += square_sample(q.x, q.y);
                n++;
            }
        }
    }
    vec3 exposed = sum / float(max(n, 1u));
    if (pc.write_radiance != 0u) imageStore(screen_radiance, ivec2(p), vec4(exposed / pc.exposure, 1.0));
    imageStore(screen_display, ivec2(p), uvec4(pack_display(display_rgb(exposed, 1.0), pc.bgra != 0u)));
}
