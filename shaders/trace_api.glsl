// The interface between shading and a trace back-end. Each back-end (trace_bvh.glsl,
// trace_rayquery.glsl) implements exactly these two functions over the world triangles (hits
// on alpha-masked triangles count only where alpha_pass says so):
//   Hit  trace(vec3 origin, vec3 dir, float tmax);     // closest hit in (0, tmax)
//   bool occluded(vec3 origin, vec3 dir, float tmax);  // any hit in (0, tmax)
// `dir` need not be unit length; t is in units of `dir`.
#ifndef TRISAMPLE_TRACE_API_GLSL
#define TRISAMPLE_TRACE_API_GLSL

#define NO_HIT 0xffffffffu

struct Hit {
    float t;
    uint triangle;   // world triangle index (original order), NO_HIT on a miss
    vec2 bary;       // barycentrics (b1, b2) of p1 and p2; p0 has 1 - b1 - b2
};

// Descriptor bindings of set 0 shared by every trace pass.
#define BINDING_FRAME      0
#define BINDING_TRIANGLES  1
#define BINDING_SHADING    2
#define BINDING_MATERIALS  3
#define BINDING_LIGHTS     4
#define BINDING_COUNTERS   5
#define BINDING_PUNCTUAL  13
#define BINDING_TEXTURES  14
#define BINDING_TRI_UVS   15
// Scene bindings of the glTF inputs (src/render/scene_gpu.rs SceneBuffers::bindings).
#define BINDING_TRI_UVS1     20
#define BINDING_TRI_TANGENTS 21
#define BINDING_TRI_COLORS   22
#define BINDING_SKY          23
// Back-end bindings: BVH nodes + BVH-ordered triangles, or the TLAS.
#define BINDING_BVH_NODES  8
#define BINDING_BVH_TRIS   9
#define BINDING_TLAS       8

// Alpha-masked geometry (glTF alphaMode MASK): specialisation constant 7. Both back-ends call
// alpha_pass (shade.glsl) on every candidate hit of a masked triangle, for closest hits and
// shadow rays alike, and skip the triangle where it fails.
layout(constant_id = 7) const bool FEATURE_ALPHA_MASK = true;
bool alpha_pass(uint triangle, vec2 bary);

// Traversal statistics (specialisation constant 11): the node visits and triangle tests of this
// invocation's rays, which add_counters (counters.glsl) sums into the level's Counters slot. Off
// except in the pipelines `perf` builds to report them (Renderer::counting_traversal), so timed
// frames never pay for the adds. The ray-query back-end cannot see inside the driver's traversal
// and leaves both at 0.
layout(constant_id = 11) const bool COUNT_TRAVERSAL = false;
uint g_node_visits = 0u;
uint g_triangle_tests = 0u;

#endif
