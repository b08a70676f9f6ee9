#version 460
// Coverage for thin features (`--coverage thin`), after a level's decision:
// one invocation per world triangle projects it with the frame camera; a sliver — smallest width
// (twice the area over the longest edge) under the level's spacing h — flags every sample of the
// level within h of its longest edge, ORed into the decision's flag bits and into the forced plane
// after them (lattice.glsl layout, `forced_word`: the straddle rule always follows it),
// so the refinement traces the finer samples around a feature the level's samples may straddle.
// A triangle with a vertex on or behind the eye plane is skipped; the edge is clipped to the
// level's sample extent grown by h. Host twin, with the reasons: src/sampling/coverage.rs.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = 64) in;
layout(push_constant) uniform PushBlock { CoverPush pc; };
layout(std140, set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
// Camera-relative world triangles (the scene's, as shading reads them).
layout(std430, set = 0, binding = 1) readonly buffer Triangles { Triangle triangles[]; };
layout(std430, set = 0, binding = 2) buffer Flags { uint flag_bits[]; };
// The finer level's blocks a flag reaches (flags.glsl).
layout(std430, set = 0, binding = 3) buffer BlockBits { uint block_bits[]; };
// Temporal reuse (pc.history): frames of history at each screen pixel (temporal.comp,
// TEMPORAL_CHECK). A pixel whose history is complete is not refined (decide.comp).
layout(set = 0, binding = 4, r32ui) uniform readonly uimage2D history_frames;

#include "camera.glsl"
#include "lattice.glsl"
#include "flags.glsl"
#include "history.glsl"

bool history_complete(vec2 s) {
    return pc.history != 0u && history_frames_at(s) >= pc.history;
}

// Screen position of a camera-relative point; false on or behind the eye plane (the inverse of
// camera_dir).
bool project(vec3 p, out vec2 s) {
    vec3 d = p - frame.cam_eye.xyz;
    float z = dot(d, frame.cam_forward.xyz);
    s = vec2(0.0);
    if (!(z > 0.0)) return false;
    vec3 r = frame.cam_right.xyz, u = frame.cam_up.xyz;
    float ndc_x = dot(d, r) / (z * dot(r, r));
    float ndc_y = dot(d, u) / (z * dot(u, u));
    vec2 screen = vec2(frame.screen);
    s = vec2((ndc_x + 1.0) * 0.5 * screen.x, (1.0 - ndc_y) * 0.5 * screen.y);
    return true;
}

float length2(vec2 v) { return dot(v, v); }

// The part of segment a–b inside [lo, hi] (Liang–Barsky); false when it misses the box.
bool clip_segment(inout vec2 a, inout vec2 b, vec2 lo, vec2 hi) {
    vec2 d = b - a;
    float t0 = 0.0, t1 = 1.0;
    float ps[4] = float[4](-d.x, d.x, -d.y, d.y);
    float qs[4] = float[4](a.x - lo.x, hi.x - a.x, a.y - lo.y, hi.y - a.y);
    for (int k = 0; k < 4; k++) {
        if (ps[k] == 0.0) {
            if (qs[k] < 0.0) return false;
        } else {
            float r = qs[k] / ps[k];
            if (ps[k] < 0.0) t0 = max(t0, r); else t1 = min(t1, r);
        }
    }
    if (!(t0 <= t1)) return false;
    vec2 a0 = a;
    a = a0 + d * t0;
    b = a0 + d * t1;
    return true;
}

float distance2_to_segment(vec2 p, vec2 a, vec2 b) {
    vec2 d = b - a;
    float len2 = length2(d);
    float t = len2 > 0.0 ? clamp(dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
    return length2(p - (a + d * t));
}

// Flags the samples within r of segment a–b: candidate rows, and per row the columns where the
// segment is within r vertically, each one sample wider than exact so rounding drops none.
void flag_near(vec2 a, vec2 b, float r) {
    float h = pc.spacing;
    vec2 o = pc.origin;
    int w = int(pc.dims.x), n = int(pc.dims.y);
    int j0 = max(int(floor((min(a.y, b.y) - r - o.y) / h - 0.5)) - 1, 0);
    int j1 = min(int(ceil((max(a.y, b.y) + r - o.y) / h - 0.5)) + 1, n - 1);
    uint pattern = pc.tri != 0u ? PATTERN_TRI : PATTERN_QUAD;
    for (int j = j0; j <= j1; j++) {
        float y = o.y + (float(j) + 0.5) * h;
        float x0 = min(a.x, b.x), x1 = max(a.x, b.x);
        float dy = b.y - a.y;
        if (dy != 0.0) {
            float ta = clamp((y - r - a.y) / dy, 0.0, 1.0);
            float tb = clamp((y + r - a.y) / dy, 0.0, 1.0);
            float xa = a.x + (b.x - a.x) * ta, xb = a.x + (b.x - a.x) * tb;
            x0 = min(xa, xb);
            x1 = max(xa, xb);
        }
        float shift = (pc.tri != 0u && (j & 1) == 1) ? 0.5 : 0.0;
        int i0 = max(int(floor((x0 - r - o.x) / h - 0.5 - shift)) - 1, 0);
        int i1 = min(int(ceil((x1 + r - o.x) / h - 0.5 - shift)) + 1, w - 1);
        for (int i = i0; i <= i1; i++) {
            vec2 p = sample_position(uvec2(i, j), h, pattern, o);
            if (distance2_to_segment(p, a, b) <= r * r && !history_complete(p)) {
                set_forced(ivec2(i, j), pc.dims, pc.reach, pc.fine_blocks);
            }
        }
    }
}

void main() {
    // A 2D dispatch past maxComputeWorkGroupCount[0] workgroups (over ~4M triangles).
    uint t = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * 64u + gl_LocalInvocationID.x;
    if (t >= frame.triangle_count) return;
    Triangle tri = triangles[t];
    vec2 s[3];
    if (!project(tri.p0.xyz, s[0]) || !project(tri.p1.xyz, s[1]) || !project(tri.p2.xyz, s[2])) return;
    float l0 = length2(s[1] - s[0]), l1 = length2(s[2] - s[1]), l2 = length2(s[0] - s[2]);
    // The first of equal longest edges (the host twin's choice).
    int k = (l1 > l0 && l1 >= l2) ? 1 : ((l2 > l0 && l2 > l1) ? 2 : 0);
    vec2 e1 = s[1] - s[0], e2 = s[2] - s[0];
    float area2 = abs(e1.x * e2.y - e1.y * e2.x);
    float longest = sqrt(k == 0 ? l0 : (k == 1 ? l1 : l2));
    float width = longest > 0.0 ? area2 / longest : 0.0;
    float h = pc.spacing;
    // NaN (a vertex at infinity) is no sliver.
    if (!(width < h)) return;
    vec2 a = s[k], b = s[(k + 1) % 3];
    float r = h;
    // The level's sample extent grown by r: x from ½h to w·h (a tri level's odd rows), y from
    // ½h to (n − ½)h, past the origin.
    vec2 lo = pc.origin + vec2(0.5 * h - r);
    vec2 hi = pc.origin + vec2(float(pc.dims.x) * h + r, (float(pc.dims.y) - 0.5) * h + r);
    if (!clip_segment(a, b, lo, hi)) return;
    flag_near(a, b, r);
}
