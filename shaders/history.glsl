// Temporal reuse's per-pixel verdict, as the decisions read it: the frames of history at the
// screen pixel under a sample (temporal.comp, TEMPORAL_CHECK: 0 where it was rejected,
// the pushed frame count where it is complete). The includer declares `history_frames` (r32ui image).
#ifndef TRISAMPLE_HISTORY_GLSL
#define TRISAMPLE_HISTORY_GLSL

uint history_frames_at(vec2 s) {
    ivec2 px = clamp(ivec2(floor(s)), ivec2(0), imageSize(history_frames) - 1);
    return imageLoad(history_frames, px).r;
}

#endif
