// Structures shared by the host and every shader: the one source of truth for their layout.
// Each struct here is mirrored by a #[repr(C)] struct in src/layout.rs; tests/layout.rs reads the
// member offsets out of the compiled SPIR-V and checks them against the Rust side.
#ifndef TRISAMPLE_COMMON_GLSL
#define TRISAMPLE_COMMON_GLSL

// Per-frame constants (uniform buffer, std140).
struct FrameUniforms {
    vec4 cam_eye;        // xyz: eye position (world)
    vec4 cam_right;      // xyz: camera right * tan(fov_y / 2) * aspect
    vec4 cam_up;         // xyz: camera up * tan(fov_y / 2)
    vec4 cam_forward;    // xyz: unit view direction
    vec4 background;     // rgb: radiance of a miss
    uvec2 screen;        // screen width, height in pixels
    uint max_bounces;    // specular bounces after the primary hit
    uint light_samples;  // shadow rays per diffuse hit (fixed stratified pattern)
    uint light_count;    // emissive triangles in `lights`
    uint triangle_count; // world triangles
    float exposure;      // linear scale before the tone curve
    uint punctual_count; // point and directional lights in `punctual`
};

// A material's use of a texture (src/scene TextureRef, placed in an array by
// src/scene/textures.rs).
struct TexRef {
    vec4 row0;           // xyz: u' = row0 · (u, v, 1) (KHR_texture_transform), w unused
    vec4 row1;           // xyz: v' = row1 · (u, v, 1), w unused
    int slot;            // texture array (element of binding 14), -1: none
    int layer;           // layer of that array
    uint tex_coord;      // 0: TEXCOORD_0, 1: TEXCOORD_1
    float lod_bias;      // ½·log2 |det| of the transform: its change of texel density
};

#define ALPHA_OPAQUE 0u
#define ALPHA_MASK   1u

// Material.emittance.w's bits (floatBitsToUint): set when the surface emits from both sides (glTF
// doubleSided); clear, it emits only to the side its vertex normals point to.
#define MATERIAL_EMITS_BOTH_SIDES 1u

// A material: the paper's five properties plus a base colour, and the maps that feed them.
struct Material {
    vec4 base_color;     // rgb albedo (diffuse and metal tint), a: alpha (coverage of a mask)
    vec4 emittance;      // rgb emitted radiance, w's bits: MATERIAL_EMITS_BOTH_SIDES or 0
    float roughness;     // 0 = mirror, 1 = widest lobe
    float reflectance;   // share reflected specularly (metal/mirror)
    float transparency;  // share transmitted through a dielectric
    float ior;           // index of refraction of the dielectric
    uint alpha_mode;     // ALPHA_OPAQUE or ALPHA_MASK
    float alpha_cutoff;  // a mask passes rays where alpha < cutoff
    float normal_scale;  // glTF normalTexture.scale
    float occlusion_strength; // glTF occlusionTexture.strength
    TexRef base_color_tex;    // sRGB: × base colour (rgb) and alpha (a)
    TexRef metal_rough_tex;   // linear: B × reflectance, G × roughness
    TexRef normal_tex;        // linear: tangent-space normal
    TexRef occlusion_tex;     // linear: R = occlusion of the sky and ground light
    TexRef emissive_tex;      // sRGB: × emittance
};

// Per-triangle flags (TriShading.n1.w's bits): which optional per-triangle data it has.
#define TRI_HAS_COLORS   1u
#define TRI_HAS_TANGENTS 2u
#define TRI_HAS_UV1      4u
#define TRI_MASKED       8u

// Three vec4 per world triangle, one per vertex: vertex colours (linear RGBA) or tangents
// (camera-relative xyz, w = bitangent sign).
struct TriVec4 {
    vec4 v0;
    vec4 v1;
    vec4 v2;
};

// The sky (src/scene/rig.rs): radiance zenith → horizon above the horizon, ground below.
struct SkyGpu {
    vec4 zenith;         // rgb radiance straight up
    vec4 horizon;        // rgb radiance at the horizon
    vec4 ground;         // rgb radiance below the horizon
    vec4 up;             // xyz: world up (unit); w: 0 = no sky, 1 = a sky that lights, 2 = one that
                         // is also the background
};

// Texture coordinates of a world triangle's vertices.
struct TriUv {
    vec4 uv01;           // xy: uv of p0, zw: uv of p1
    vec4 uv2_pad;        // xy: uv of p2, zw unused
};

// A world-space triangle. In the BVH's reordered copy p0.w holds the original index's bits.
struct Triangle {
    vec4 p0;
    vec4 p1;
    vec4 p2;
};

// Shading data of a world triangle: vertex normals; n0.w holds the material index's bits, n1.w
// the TRI_* flags' bits.
struct TriShading {
    vec4 n0;
    vec4 n1;
    vec4 n2;
};

// An emissive triangle, chosen for a shadow ray by its share of the scene's emitted power.
struct Light {
    uint triangle;       // index into the world triangles
    float area;          // world-space area
    float cdf_start;     // cumulative power share before this light
    float cdf_end;       // cumulative power share up to and including this light
};

// A point or directional light (glTF KHR_lights_punctual; src/scene/lights.rs has the units).
struct PunctualLightGpu {
    vec3 vector;         // point: camera-relative position; directional: unit direction of travel
    uint kind;           // PUNCTUAL_POINT or PUNCTUAL_DIRECTIONAL
    vec3 intensity;      // colour × intensity: W/sr (point, glTF candela) or W/m² (directional, lux)
    float range;         // point: distance where glTF's window reaches 0; 0 = no cutoff
};

#define PUNCTUAL_POINT       0u
#define PUNCTUAL_DIRECTIONAL 1u

// A node of the 4-wide BVH the compute back-end traverses (src/accel/bvh/wide.rs), its child
// boxes compressed (src/accel/bvh/quantize.rs): per axis a grid origin and step 2^(e - 127), e in
// byte a of scale_exp, and child k's planes in byte k of q_lo[a] and q_hi[a] (w unused).
struct BvhWideNode {
    vec3 origin;
    uint scale_exp;
    uvec4 q_lo;
    uvec4 q_hi;
    uvec4 child;
};

// A wide node's child word: BVH_WIDE_EMPTY (an unused slot); with BVH_WIDE_LEAF set, a leaf of
// ((word >> BVH_WIDE_COUNT_SHIFT) & 15) + 1 triangles from BVH-order index
// (word & BVH_WIDE_FIRST_MASK); otherwise the index of a wide node. Node 0 is the root.
#define BVH_WIDE_EMPTY       0xffffffffu
#define BVH_WIDE_LEAF        0x80000000u
#define BVH_WIDE_COUNT_SHIFT 27u
#define BVH_WIDE_FIRST_MASK  0x07ffffffu
// Traversal stack entries: 3 children pushed per wide level, at most 32 wide levels.
#define BVH_WIDE_STACK       96

// GPU counters of one level (or one pass); 64-bit ray count kept as two words.
struct Counters {
    uint rays_lo;
    uint rays_hi;
    uint samples;
    uint paths;
    // Only with COUNT_TRAVERSAL (trace_api.glsl), 64-bit as two words like the rays.
    uint node_visits_lo;
    uint node_visits_hi;
    uint triangle_tests_lo;
    uint triangle_tests_hi;
};

// Push constants of a trace pass over one sample level (see sampling/levels.rs).
struct TracePush {
    uvec2 dims;          // samples in x and y at this level
    float spacing;       // h: distance between samples, in screen pixels
    uint pattern;        // PATTERN_QUAD, PATTERN_TRI (odd rows shifted right by h/2), PATTERN_RGSS, PATTERN_NROOKS16, PATTERN_NROOKS8
    vec2 origin;         // screen offset of the lattice: sample (i, j) at origin + (i + ½, j + ½)·h
    uint counter;        // which Counters slot this pass adds to
    uint mode;           // TRACE_ALL, TRACE_LIST (compacted, indirect) or TRACE_FLAGS
    uint row0;           // TRACE_ALL / TRACE_FLAGS: first level row of this dispatch
    uint rows;           // ... and how many rows it covers
    uint store_row0;     // the level image holds rows from this one on (the finest level's strip)
    uint output_kind;    // OUTPUT_LEVEL (packed level colour) or OUTPUT_SCREEN (classic at S = 1)
    uint bgra;           // OUTPUT_SCREEN: display bytes in BGRA order
    uint record_hits;    // 1: write first-hit data of every traced sample (captures)
    uint write_radiance; // OUTPUT_SCREEN: 1 writes the linear radiance too
    float cone_spacing;  // the spacing a sample's texture footprint is taken at (see level_trace)
    uint sample_count;   // TRACE_SAMPLES: supersamples a listed pixel (4: rotated grid, 8/16: N-rooks)
    uint write_geo;      // 1: write each sample's packed first hit (geometry-aware decisions)
    float detail_spacing; // > 0 (the texture metric): the second footprint, in pixels, a sample's
                          // texture detail is measured against (pack.glsl, level_detail)
    uint write_prefiltered; // 1: also store each sample's colour at its level's own footprint
                            // (level_prefiltered: what finer levels interpolate)
};

#define PATTERN_QUAD 0u
#define PATTERN_TRI  1u
#define PATTERN_RGSS 2u
#define PATTERN_NROOKS16 3u
#define PATTERN_NROOKS8 4u

#define TRACE_ALL     0u
#define TRACE_LIST    1u
#define TRACE_FLAGS   2u
#define TRACE_CHECKER 3u   // the pixels with x + y even (checkerboard)
#define TRACE_SAMPLES 4u   // sample_count supersamples of each pixel the mask listed (selective)
#define TRACE_PIXEL_HITS 5u // temporal: one primary ray at each pixel centre, its first hit only

#define OUTPUT_LEVEL  0u
#define OUTPUT_SCREEN 1u

// Per-sample state of a refined level (captures; the GPU keeps only a traced bit per sample).
#define STATE_INTERPOLATED 0u
#define STATE_TRACED       1u
#define STATE_REUSED       2u

// The indirect dispatch of a level's trace pass and the length of its sample list. x·y
// workgroups of 64 cover `count` samples, with x at most the device's maxComputeWorkGroupCount[0].
struct DispatchArgs {
    uint x;
    uint y;
    uint z;
    uint count;
};

// Push constants of the decision pass over a coarse level.
struct DecidePush {
    uvec2 dims;          // samples of the coarse level
    uint tri;            // 1: offset-row lattice
    float threshold;     // τ: flag when d >= τ
    uint record_decisions; // 1: write (contrast, flag) of every sample (captures)
    uint metric;         // METRIC_COLOUR, METRIC_GEOMETRY, METRIC_BOTH or METRIC_TEXTURE
    float spacing;       // h of the coarse level and its lattice origin (screen pixels): where
    uint history;        // 0: no history; else the frames that complete a pixel's: refine every
                         // sample whose pixel lost its history, none whose history is complete
    vec2 origin;         //    a sample's pixel is, for the history test
    float hysteresis;    // > 0: flagged down to hysteresis·τ where the frame before flagged nearby
    int reach;           // the finer level's support reach (lattice.rs `reach`), for its block map
    uvec2 fine_blocks;   // 8×8 blocks of the finer level (flags.glsl)
};

// Push constants of the coverage pass over a decided level (`--coverage thin`, cover.comp).
struct CoverPush {
    uvec2 dims;          // samples of the level
    vec2 origin;         // its lattice origin: sample (i, j) at origin + (i + ½ [+ ½ odd tri rows], j + ½)·h
    float spacing;       // h: the sliver width and the flagging radius, in screen pixels
    uint tri;            // 1: offset-row lattice
    int reach;           // the finer level's support reach, for its block map (flags.glsl)
    uint history;        // 0: no history; else the frames that complete it: complete pixels are not flagged
    uvec2 fine_blocks;   // 8×8 blocks of the finer level
};

#define METRIC_COLOUR   0u
#define METRIC_GEOMETRY 1u
#define METRIC_BOTH     2u
#define METRIC_TEXTURE  3u

// The support of one class of fine samples (sample (i, j) is class (i & 3) + 4·(j & 3)),
// relative to its base coarse sample (i >> 1, j >> 1); src/sampling/lattice.rs `support_table`.
struct SupportClass {
    ivec4 taps01;        // offsets (di, dj) of taps 0 and 1
    ivec4 taps23;        // ... of taps 2 and 3 (tri: tap 3 repeats tap 0 with weight 0)
    vec4 weights;
    int parent;          // the tap of largest weight, the first on ties
    int has_coincident;  // 1: a coarse sample sits at the very position (nested lattice)
    ivec2 coincident;    // its offset
    ivec4 row_taps;      // tri, a triangle tap on a row outside the level: linear along the
    vec2 row_weights;    // nearest row instead (sampling/lattice.rs `tri_row_taps`)
    uint empty;          // 1: the fine level's pattern holds no sample here (N-rooks 8): never traced
    uint pad;
};

#define SUPPORT_CLASSES 16

// Push constants of the refinement pass over the fine level's rows [row0, row0 + rows): each
// fine sample is reused, appended to the trace list, or interpolated.
struct RefinePush {
    uvec2 fine_dims;
    uvec2 coarse_dims;
    vec2 fine_origin;
    vec2 coarse_origin;
    float fine_spacing;
    float coarse_spacing;
    uint tri;            // 1: offset-row lattice (both levels)
    uint rule;           // RULE_PARENT, RULE_SUPPORT or RULE_STRADDLE
    uint nested;         // 1: coincident coarse samples are reused
    uint row0;           // first fine row refined by this dispatch (a multiple of 8)
    uint rows;           // fine rows refined by this dispatch
    uint store_row0;     // the fine image holds rows from this one on
    uint max_groups_x;   // the device's maxComputeWorkGroupCount[0] (for DispatchArgs)
    uint table_base;     // this level's first SupportClass in the table
    uint fine_geo;       // 1: the fine level is decided from too: write its non-traced samples' hits
    uint lazy;           // 1: the finest level of a frame that does not keep what it can recompute:
                         // only traced samples are marked, the resolve computes the others
    uint fine_prefiltered; // 1: the fine level keeps its prefiltered colours too (fine_prefiltered)
    float threshold;     // RULE_STRADDLE: τ, the colour range under which a support agrees
};

#define RULE_PARENT  0u
#define RULE_SUPPORT 1u
#define RULE_STRADDLE 2u

// Push constants of the temporal pass (reuse across frames): the previous frame's camera in the
// current frame's coordinates (FrameUniforms' conventions), and how history is kept.
struct TemporalPush {
    vec4 prev_eye;
    vec4 prev_right;
    vec4 prev_up;
    vec4 prev_forward;
    uvec2 screen;
    uint history_valid;  // 0: the first frame (or the first after a reset): no history
    uint history_frames; // a still pixel's history is complete (frozen) at this many frames
    float exposure;
    uint bgra;           // display bytes in BGRA order
    uint mode;           // TEMPORAL_BLEND, or TEMPORAL_CHECK (which pixels keep history)
    uint still;          // frames in a row the camera held still, this one included (0: it moved)
};

#define TEMPORAL_BLEND 0u
#define TEMPORAL_CHECK 1u
// The most frames a still pixel's history takes to complete: the unjittered first frame and the
// first 8 jitters (render/temporal.rs: the centre 2×2 and the corners of the 4×4 grid, a
// balanced set), for a finest pattern of 4 samples a pixel or fewer; denser patterns complete
// with fewer (render/temporal.rs `complete_frames`, pushed as TemporalPush.history_frames and
// DecidePush/CoverPush.history). Complete history is frozen, and the decision refines none of its
// samples (rays only where history fails). The other 8 jitters add nothing measurable to the
// adaptive methods: still camera, 128², FLIP at frame 9 and at frame 16 of a 17-frame history
// within 4 % on the Cornell box and the thin features (docs/performance/motion.md).
#define HISTORY_FRAMES 9u
// Frames of history a pixel holds at most where the view moved (temporal.comp); a complete
// history holds more, so a moving pixel is never complete.
#define MOVING_FRAMES 2u

// Push constants of the resolve pass: finest rows -> screen rows [row0, row0 + rows), tone mapped.
struct ResolvePush {
    uvec2 screen;        // screen pixels
    uvec2 fine;          // samples of the finest level
    uint ss;             // S: finest samples per screen pixel along each axis
    uint tri;            // 1: the frame's lattice is offset-row (the coarser level's, lazy supports)
    uint row0;           // first screen row of this dispatch
    uint rows;           // screen rows of this dispatch
    uint store_row0;     // the finest image holds rows from this one on
    float exposure;      // level colours are exposure-scaled; the radiance output is not
    uint bgra;           // display bytes in BGRA order
    uint write_radiance; // 1: write the linear radiance too (it is read back or kept)
    uvec2 coarse;        // samples of the level before the finest (lazy)
    uint lazy;           // 1: non-traced finest samples are computed here from the coarser level
    uint nested;         // 1: coincident coarse samples are reused (lazy)
    uint table_base;     // the finest level's first SupportClass in the table (lazy)
    uint pattern;        // the finest level's PATTERN_*: tri maps odd rows back to square, N-rooks
                         // sums its 16 (or 8) samples a pixel in the pattern's order
};

// Push constants of the passes of the methods users pick instead: fxaa, upscale,
// sharpen, reconstruct, mask, combine.
struct PostPush {
    uvec2 screen;        // screen pixels
    uvec2 source;        // pixels of the source image (upscale: the low-resolution frame)
    float scale;         // upscale: screen pixels per source pixel
    float exposure;      // source radiance is not exposure-scaled; supersamples are
    float param;         // mask: threshold; sharpen: sharpness in stops
    uint mode;           // upscale: 0 bilinear, 1 edge (EASU)
    uint sample_count;   // combine: supersamples a pixel
    uint write_radiance; // 1: write the linear radiance too
    uint max_groups_x;   // mask: the device's maxComputeWorkGroupCount[0]
    uint bgra;           // display bytes in BGRA order
};

#endif
