// Sample positions on the screen and the camera rays through them (ALGORITHM.md §2).
#ifndef TRISAMPLE_CAMERA_GLSL
#define TRISAMPLE_CAMERA_GLSL

// Rotated-grid 4× pattern: offsets from the pixel centre in 1/16 pixel (the standard 4× MSAA
// positions), sample k = (i mod 2) + 2·(j mod 2) of the pixel.
const vec2 RGSS_OFFSETS[4] = vec2[4](vec2(-2.0, -6.0), vec2(6.0, -2.0), vec2(-6.0, 2.0), vec2(2.0, 6.0));

// Screen position (pixels, origin top-left) of sample (i, j) of a level with spacing h:
// quad x = (i + ½)·h, tri x = (i + ½ + ½·(j mod 2))·h; y = (j + ½)·h; plus the lattice origin.
// RGSS (h = ½): four samples per pixel at the rotated-grid offsets.
vec2 sample_position(uvec2 ij, float h, uint pattern, vec2 origin) {
    if (pattern == PATTERN_RGSS) {
        vec2 pixel_centre = vec2(ij / 2u) + 0.5;
        return origin + pixel_centre + RGSS_OFFSETS[(ij.x & 1u) + 2u * (ij.y & 1u)] / 16.0;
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

// Direction of the camera ray through a screen position (not normalised).
vec3 camera_dir(vec2 screen) {
    vec2 ndc = vec2(2.0 * screen.x / float(frame.screen.x) - 1.0,
                    1.0 - 2.0 * screen.y / float(frame.screen.y));
    return frame.cam_forward.xyz + ndc.x * frame.cam_right.xyz + ndc.y * frame.cam_up.xyz;
}

#endif
