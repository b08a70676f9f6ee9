#version 460
// Checkerboard reconstruction: the frame traced the pixels with x + y even; each other pixel is
// filled from its four neighbours (all traced), along the edge where there is one: the pair
// (west–east or north–south) whose lumas differ less than half as much as the other pair's is
// averaged alone, else all four are. At the image's border the missing neighbours drop out.
// Traced pixels are left as they are (the trace wrote their radiance and display colour).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "pack.glsl"
#include "tonemap.glsl"
#include "post.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { PostPush pc; };
layout(set = 0, binding = 0, rgba32f) uniform image2D screen_radiance;
layout(set = 0, binding = 1, r32ui) uniform writeonly uimage2D screen_display;

bool inside(ivec2 p) {
    return all(greaterThanEqual(p, ivec2(0))) && all(lessThan(uvec2(p), pc.screen));
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (!inside(p) || ((p.x + p.y) & 1) == 0) return;
    const ivec2 OFF[4] = ivec2[4](ivec2(-1, 0), ivec2(1, 0), ivec2(0, -1), ivec2(0, 1));  // W E N S
    vec3 c[4];
    bool ok[4];
    float l[4];
    for (int k = 0; k < 4; k++) {
        ok[k] = inside(p + OFF[k]);
        c[k] = ok[k] ? imageLoad(screen_radiance, p + OFF[k]).rgb : vec3(0.0);
        l[k] = luma(display_rgb(c[k], pc.exposure));
    }
    bool h = ok[0] && ok[1], v = ok[2] && ok[3];
    float dh = abs(l[0] - l[1]), dv = abs(l[2] - l[3]);
    vec3 sum = vec3(0.0);
    float n = 0.0;
    bool only_h = h && (!v || dh < 0.5 * dv);
    bool only_v = v && !only_h && (!h || dv < 0.5 * dh);
    for (int k = 0; k < 4; k++) {
        bool use = ok[k] && (only_h ? k < 2 : only_v ? k >= 2 : true);
        if (use) {
            sum += c[k];
            n += 1.0;
        }
    }
    vec3 radiance = sum / max(n, 1.0);
    imageStore(screen_radiance, p, vec4(radiance, 1.0));
    imageStore(screen_display, p, uvec4(pack_display(display_rgb(radiance, pc.exposure), pc.bgra != 0u)));
}
