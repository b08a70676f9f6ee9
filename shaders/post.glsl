// What the passes of the methods users pick instead share (fxaa, upscale, sharpen, reconstruct,
// mask, combine): luma of a display colour, and reading the packed display image.
#ifndef TRISAMPLE_POST_GLSL
#define TRISAMPLE_POST_GLSL

// Perceived brightness of a display (sRGB-encoded) colour, Rec. 601 weights as FXAA uses.
float luma(vec3 display) {
    return dot(display, vec3(0.299, 0.587, 0.114));
}

vec3 unpack_display(uint v, bool bgra) {
    vec4 c = unpackUnorm4x8(v);
    return bgra ? c.bgr : c.rgb;
}

#endif
