// The camera ray through a screen position. Where the samples sit on the screen is lattice.glsl's
// (`sample_position`, docs/ALGORITHM.md §2); this file only turns a position into a ray.
#ifndef TRISAMPLE_CAMERA_GLSL
#define TRISAMPLE_CAMERA_GLSL

#include "lattice.glsl"

// Direction of the camera ray through a screen position (not normalised).
vec3 camera_dir(vec2 screen) {
    vec2 ndc = vec2(2.0 * screen.x / float(frame.screen.x) - 1.0,
                    1.0 - 2.0 * screen.y / float(frame.screen.y));
    return frame.cam_forward.xyz + ndc.x * frame.cam_right.xyz + ndc.y * frame.cam_up.xyz;
}

#endif
