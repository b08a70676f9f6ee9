#version 460
// Reuse across frames: each pixel's centre is carried back to where it was on the
// previous frame's screen — through its first hit at its depth (static geometry, a moving
// camera), or as a direction on a miss — and the previous result there is blended in where it
// still shows the same surface: the same object (or both misses), normals within 25°, and the
// previous hit within 1 % of the depth of this hit's tangent plane (the host twin's test,
// src/oracles/temporal.rs `HistoryTest`). Where the view moved, every tap of the 4×4
// Catmull-Rom fetch must pass that test too (near an edge the frame is its own), and history is
// clipped to this frame's 3×3 neighbourhood (a moving edge cannot leave a ghost wider than that);
// a pixel whose first hit is a mirror or refraction keeps none (what it shows moves with the view).
// It is weighted 1 − 1/n after n frames of it (a running mean over the jittered lattices of a
// still camera, at most pc.history_frames deep and then frozen, or MOVING_FRAMES in motion). Where the
// test fails, or on the first frame, the pixel is this frame's alone. In TEMPORAL_CHECK mode
// (before the decisions) it only records, per pixel, how many frames of history the centre's
// test keeps: disocclusion, where the decision refines.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "tonemap.glsl"
#include "pack.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { TemporalPush pc; };
layout(std140, set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D screen_radiance;
layout(set = 0, binding = 2, r32ui) uniform writeonly uimage2D screen_display;
layout(set = 0, binding = 3, rgba32ui) uniform readonly uimage2D hits_now;
layout(set = 0, binding = 4, rgba32ui) uniform readonly uimage2D hits_before;
layout(set = 0, binding = 5, rgba32f) uniform readonly image2D history_before;
layout(set = 0, binding = 6, rgba32f) uniform writeonly image2D history_now;
// TEMPORAL_CHECK (before the decisions): the frames of history each pixel keeps, 0 where the
// test fails — decide.comp refines there (rays where reuse fails).
layout(set = 0, binding = 7, r32ui) uniform writeonly uimage2D history_frames;

const uint MISS = 0xffffffffu;
const float NORMAL_COS = 0.90630779;  // cos 25°
const float PLANE_SHARE = 0.01;
// Where the view moved: history is clipped to this frame's 3×3 mean ± γσ (variance clipping,
// tighter than min/max: less ghosting), and held at most MOVING_FRAMES (common.glsl) deep — every
// frame of motion resamples history, and the blur of a deep history compounds. Orbit, 128², footprint
// rule, no jitter in motion, before the mirror rule, quad rgss τ 0.02, FLIP: checker 0.0375 at 4
// frames, 0.0337 at 2 (γ 0.5 at 4: 0.0372), 0.0322 without reuse; thin 0.0364 at 4, 0.0363 at 2,
// 0.0392 without.
const float VARIANCE_GAMMA = 1.0;

struct Pinhole { vec3 eye; vec3 right; vec3 up; vec3 forward; };

vec3 ray_dir(Pinhole c, vec2 s) {
    vec2 ndc = vec2(2.0 * s.x / float(pc.screen.x) - 1.0, 1.0 - 2.0 * s.y / float(pc.screen.y));
    return c.forward + ndc.x * c.right + ndc.y * c.up;
}

// Screen position of direction d from the camera's eye; false behind it.
bool project(Pinhole c, vec3 d, out vec2 s) {
    float z = dot(d, c.forward);
    if (!(z > 0.0)) return false;
    vec2 ndc = vec2(dot(d, c.right) / (z * dot(c.right, c.right)), dot(d, c.up) / (z * dot(c.up, c.up)));
    s = vec2((ndc.x + 1.0) * 0.5 * float(pc.screen.x), (1.0 - ndc.y) * 0.5 * float(pc.screen.y));
    return true;
}

vec3 hit_normal(uvec4 h) {
    vec2 p = unpackSnorm2x16(h.z);
    vec3 n = vec3(p, 1.0 - abs(p.x) - abs(p.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return normalize(n);
}

// Whether the previous frame's pixel t saw the surface this pixel's hit h (at point p) is on.
bool same_surface(Pinhole before, uvec4 h, vec3 p, ivec2 t) {
    uvec4 b = imageLoad(hits_before, t);
    if (b.x != h.x) return false;
    if (h.x == MISS) return true;
    vec3 n = hit_normal(h);
    if (dot(n, hit_normal(b)) < NORMAL_COS) return false;
    vec3 q = before.eye + normalize(ray_dir(before, vec2(t) + 0.5)) * uintBitsToFloat(b.y);
    return abs(dot(q - p, n)) <= PLANE_SHARE * uintBitsToFloat(h.y);
}

// Catmull-Rom weights of the four taps around fractional position f (one axis).
vec4 catmull_rom(float f) {
    float f2 = f * f, f3 = f2 * f;
    return vec4(-0.5 * f3 + f2 - 0.5 * f, 1.5 * f3 - 2.5 * f2 + 1.0, -1.5 * f3 + 2.0 * f2 + 0.5 * f, 0.5 * f3 - 0.5 * f2);
}

// History at previous-screen position q, Catmull-Rom over the 4×4 taps around it (bilinear
// would blur a little more on every frame of motion, and the blur compounds through the running
// mean); false where a tap did not see this surface.
bool fetch_history(Pinhole before, uvec4 h, vec3 p, vec2 q, out vec3 hist) {
    hist = vec3(0.0);
    vec2 f = q - 0.5;
    ivec2 t0 = ivec2(floor(f));
    vec2 w = f - vec2(t0);
    ivec2 last = ivec2(pc.screen) - 1;
    vec4 wx = catmull_rom(w.x), wy = catmull_rom(w.y);
    vec3 sum = vec3(0.0);
    for (int k = 0; k < 16; k++) {
        ivec2 t = clamp(t0 + ivec2(k % 4 - 1, k / 4 - 1), ivec2(0), last);
        if (!same_surface(before, h, p, t)) return false;
        sum += wx[k % 4] * wy[k / 4] * imageLoad(history_before, t).rgb;
    }
    hist = max(sum, vec3(0.0));
    return true;
}

// History clipped to this frame's 3×3 mean ± VARIANCE_GAMMA·σ around pixel px.
vec3 clip_to_neighbourhood(ivec2 px, vec3 hist) {
    vec3 m1 = vec3(0.0), m2 = vec3(0.0);
    for (int k = 0; k < 9; k++) {
        ivec2 n = clamp(px + ivec2(k % 3 - 1, k / 3 - 1), ivec2(0), ivec2(pc.screen) - 1);
        vec3 v = imageLoad(screen_radiance, n).rgb;
        m1 += v;
        m2 += v * v;
    }
    m1 /= 9.0;
    vec3 sigma = sqrt(max(m2 / 9.0 - m1 * m1, vec3(0.0)));
    return clamp(hist, m1 - VARIANCE_GAMMA * sigma, m1 + VARIANCE_GAMMA * sigma);
}

// The frames of history a kept pixel holds before this frame, as the blend counts them: in
// motion at most MOVING_FRAMES (never complete); on a still camera at most the frames it has held
// still, so the mean restarts from the last moving frame (which stands for a reset's unjittered
// first frame) and completes on the same jitters as after a reset.
float held_frames(float stored) {
    return pc.still == 0u ? min(stored, float(MOVING_FRAMES)) : min(stored, float(pc.still));
}

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(px), pc.screen))) return;
    Pinhole now = Pinhole(frame.cam_eye.xyz, frame.cam_right.xyz, frame.cam_up.xyz, frame.cam_forward.xyz);
    Pinhole before = Pinhole(pc.prev_eye.xyz, pc.prev_right.xyz, pc.prev_up.xyz, pc.prev_forward.xyz);
    uvec4 h = imageLoad(hits_now, px);
    vec3 d = normalize(ray_dir(now, vec2(px) + 0.5));
    vec3 p = now.eye + d * uintBitsToFloat(h.y);
    vec2 q = vec2(0.0);
    bool on_screen = pc.history_valid != 0u
        && project(before, h.x == MISS ? d : p - before.eye, q)
        && all(greaterThanEqual(q, vec2(0.0))) && all(lessThan(q, vec2(pc.screen)));
    bool kept = on_screen && same_surface(before, h, p, ivec2(floor(q)));
    // The previous pixel's history: its result and, in alpha, the frames it holds.
    vec4 previous = kept ? imageLoad(history_before, ivec2(floor(q))) : vec4(0.0);
    float held = kept ? held_frames(previous.a) : 0.0;
    if (pc.mode == TEMPORAL_CHECK) {
        // Where the centre's test fails the decision refines; where history is complete
        // (pc.history_frames, a still camera) it refines nothing. Edges, mirrors and refractions in
        // motion, which the blend below leaves to this frame, refine by their contrast.
        imageStore(history_frames, px, uvec4(uint(held)));
        return;
    }
    vec3 c = imageLoad(screen_radiance, px).rgb;
    float frames = 1.0;
    vec3 out_c = c;
    // Moved: the host's camera test (pc.still), not this pixel's reprojection, which is zero for a
    // miss under a translation and tiny under a slow pan.
    bool moved = pc.still == 0u;
    // A still pixel's history is its own previous value (the test passed at its own centre).
    vec3 hist = previous.rgb;
    // Where the view moved, history is kept only where every tap of its fetch saw this surface.
    // A pixel near an edge mixes surfaces that move apart: resampled through this one's motion,
    // its history is wrong, and the frame alone is better. Orbit, 128², Cornell box, quad rgss
    // τ 0.02, no jitter in motion: FLIP 0.0187 blending there (bilinear over the taps that
    // pass), 0.0136 not; 0.0130 without reuse.
    if (kept && moved) kept = fetch_history(before, h, p, q, hist);
    // A mirror or a refraction shows what moves with the view: its history is wrong in motion
    // (orbit, checker 128²: a streak along the glass sphere's rim in the FLIP map).
    if (kept && moved && h.w != 0u) kept = false;
    if (kept && !moved && held >= float(pc.history_frames)) {
        // Complete: the decision refined none of this pixel's samples, so this frame's values
        // there are interpolated; they must not enter the mean. Frozen until the view moves.
        out_c = hist;
        frames = held;
    } else if (kept) {
        // Clamp only where the view moved: clamping a still pixel's history to one frame's
        // neighbourhood would pull the mean toward that frame (an interpolated region's
        // neighbourhood is nearly flat), so the jittered frames would never average out.
        if (moved) hist = clip_to_neighbourhood(px, hist);
        frames = min(held + 1.0, moved ? float(MOVING_FRAMES) : float(pc.history_frames));
        out_c = mix(hist, c, 1.0 / frames);
    }
    imageStore(history_now, px, vec4(out_c, frames));
    imageStore(screen_display, px, uvec4(pack_display(display_rgb(out_c, pc.exposure), pc.bgra != 0u)));
}
