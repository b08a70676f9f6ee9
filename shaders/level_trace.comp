#version 460
// trisample: backend-variants
// The trace pass of one level: shoots the ray chain for the level's samples and stores their
// exposure-scaled radiance, packed as three half floats (pack.glsl), in the level image (or, for the finest level, in the
// strip of rows the image holds). Which samples: every sample of a range of rows (level 0, full
// sampling), the compacted list the refinement pass appended (indirect dispatch), or — the simple
// variant measured against it — every sample of a range of rows whose traced bit is set.
// Classic at S = 1 has no level between the rays and the screen: OUTPUT_SCREEN writes the
// radiance and the tone-mapped display colour of the pixel directly.
#extension GL_GOOGLE_include_directive : require

#include "common.glsl"
#include "trace_api.glsl"
#ifdef BACKEND_RAYQUERY
#include "trace_rayquery.glsl"
#else
#include "trace_bvh.glsl"
#endif
#include "shade.glsl"
#include "camera.glsl"
#include "counters.glsl"
#include "pack.glsl"
#include "tonemap.glsl"
#include "lattice.glsl"
#include "geometry.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(push_constant) uniform PushBlock { TracePush pc; };
layout(set = 0, binding = 6, rg32ui) uniform writeonly uimage2D level_color;
layout(set = 0, binding = 7, rgba32f) uniform writeonly image2D screen_radiance;
layout(set = 0, binding = 16, r32ui) uniform writeonly uimage2D screen_display;
layout(std430, set = 0, binding = 10) readonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 11) readonly buffer Args { DispatchArgs args; };
// Selective supersampling (TRACE_SAMPLES): one packed sample a slot, in list order.
layout(std430, set = 0, binding = 18) writeonly buffer Samples { uvec2 samples[]; };
layout(std430, set = 0, binding = 12) readonly buffer Traced { uint traced_bits[]; };
// Captures only (record_hits: capture targets bind one vec4 per sample of the level, frames a
// dummy never written): the first hit's (distance, octahedral normal, material), -1 on a miss.
layout(std430, set = 0, binding = 17) writeonly buffer Hits { vec4 hits[]; };
// Geometry-aware decisions (write_geo): each sample's packed first hit (geometry.glsl), for the
// levels a finer one is decided from; the object key of every world triangle.
layout(set = 0, binding = 24, rg32ui) uniform writeonly uimage2D level_geo;
layout(std430, set = 0, binding = 25) readonly buffer ObjectKeys { uint object_keys[]; };
// Temporal reuse (TRACE_PIXEL_HITS): each pixel centre's first hit — object key (GEO_MISS on a
// miss), distance along the normalised ray (-1 on a miss), snorm16 octahedral shading normal,
// and 1 where its radiance depends on the view (a mirror or refracted ray follows), else 0.
layout(set = 0, binding = 27, rgba32ui) uniform writeonly uimage2D pixel_hits;
// Texture detail on the nested lattice (write_prefiltered): each sample's colour with its
// base-colour texture at the level's own footprint, which finer levels interpolate (docs/
// ALGORITHM.md, texture detail); level_color keeps the finest footprint's, which they reuse.
layout(set = 0, binding = 28, rg32ui) uniform writeonly uimage2D level_prefiltered;

// Whether a first hit's radiance follows a mirror or refracted ray (radiance's continue_chain
// at depth 0): what it shows moves with the view, not with the surface.
bool view_dependent(Surface s, Hit h, vec3 dir) {
    if (!(FEATURE_REFLECTION || FEATURE_REFRACTION) || frame.max_bounces == 0u) return false;
    Material m = materials[s.material];
    // Maps only scale reflectance down, and transparency is not mapped: most hits stop here.
    if (m.reflectance <= 0.0 && m.transparency <= 0.0) return false;
    Inputs in_ = shade_inputs(m, h, dir, 0.0, s);
    Specular sp = specular_shares(s, m, in_, dir);
    vec3 mirror = sp.spec * (1.0 - in_.roughness);
    return max(mirror.r, max(mirror.g, mirror.b)) > MIN_WEIGHT
        || (FEATURE_REFRACTION && max(sp.trans.r, max(sp.trans.g, sp.trans.b)) > MIN_WEIGHT);
}

// The sample's radiance with its base-colour texture taken at the texture metric's second
// footprint (the level's spacing against the finest level's; `radiance` leaves the change in
// g_detail_delta).
vec3 at_second_footprint(vec3 L) {
    return max(L + g_detail_delta, vec3(0.0));
}

// The texture metric: how far the sample's display colour moves between its radiance L and
// `second` (at_second_footprint), summed over R, G and B like the decision's contrast. Texture
// detail between the two scales is what this level's interpolation cannot reproduce, though the
// colours around it may agree.
float texture_detail(vec3 L, vec3 second) {
    vec3 d = abs(display_rgb(L, frame.exposure) - display_rgb(second, frame.exposure));
    return d.x + d.y + d.z;
}

// One primary ray at pixel ij's centre, unjittered (reprojection moves pixel centres).
void trace_pixel_hit(uvec2 ij) {
    vec3 dir = camera_dir(vec2(ij) + 0.5);
    Hit h = trace_counted(frame.cam_eye.xyz, dir, 1e30);
    uvec4 rec = uvec4(GEO_MISS, floatBitsToUint(-1.0), 0u, 0u);
    if (h.triangle != NO_HIT) {
        Surface s = surface_at(h, dir);
        uint view = view_dependent(s, h, dir) ? 1u : 0u;
        rec = uvec4(object_keys[h.triangle], floatBitsToUint(h.t * length(dir)), packSnorm2x16(encode_normal(s.ns)), view);
    }
    imageStore(pixel_hits, ivec2(ij), rec);
}

// Which sample this invocation traces, if any (TRACE_SAMPLES: `slot` is its place in the list of
// supersamples).
bool select_sample(out uvec2 ij, out uint slot) {
    slot = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * 64u + gl_LocalInvocationIndex;
    if (pc.mode == TRACE_LIST || pc.mode == TRACE_SAMPLES) {
        if (slot >= args.count) return false;
        uint packed = list[pc.mode == TRACE_LIST ? slot : slot / pc.sample_count];
        ij = uvec2(packed & 0xffffu, packed >> 16);
        return true;
    }
    ij = uvec2(gl_GlobalInvocationID.x, pc.row0 + gl_GlobalInvocationID.y);
    if (ij.x >= pc.dims.x || ij.y >= pc.dims.y || gl_GlobalInvocationID.y >= pc.rows) return false;
    if (pc.mode == TRACE_CHECKER) return ((ij.x + ij.y) & 1u) == 0u;
    // A level traced in full traces the samples of its pattern: not an N-rooks 8 pixel's empty cells.
    if (pc.mode == TRACE_ALL) return pc.pattern != PATTERN_NROOKS8 || nrooks8_sample(ij & 3u) < 8u;
    return (traced_bits[traced_word(ivec2(ij), pc.dims.x)] & traced_bit(ivec2(ij))) != 0u;
}

void main() {
    uvec2 ij;
    uint slot;
    if (pc.mode == TRACE_PIXEL_HITS) {
        ij = gl_GlobalInvocationID.xy;
        bool inside = ij.x < pc.dims.x && ij.y < pc.dims.y;
        if (inside) trace_pixel_hit(ij);
        add_counters(pc.counter, inside ? g_rays : 0u, inside ? 1u : 0u);
        return;
    }
    bool has_sample = select_sample(ij, slot);
    if (has_sample) {
        vec2 screen = pc.mode == TRACE_SAMPLES
            ? pc.origin + (vec2(ij) + 0.5) + supersample_offset(slot % pc.sample_count, pc.sample_count)
            : sample_position(ij, pc.spacing, pc.pattern, pc.origin);
        PrimaryInfo info;
        // The ray cone's spread: the angle one sample covers, h pixels of the image plane at
        // distance 1 (2·|cam_up| spans the screen height). h is the level's spacing on the
        // centred lattice; on the nested one every sample may be reused as a finest-level sample,
        // so every level takes the finest spacing (a coarse footprint would blur textures there).
        float pixel_angle = 2.0 * length(frame.cam_up.xyz) / float(frame.screen.y);
        float spread = pixel_angle * pc.cone_spacing;
        g_detail_spread = pixel_angle * pc.detail_spacing;
        vec3 L = radiance(frame.cam_eye.xyz, camera_dir(screen), spread, info);
        if (pc.mode == TRACE_SAMPLES) {
            samples[slot] = pack_level(L * frame.exposure);
        } else if (pc.output_kind == OUTPUT_SCREEN) {
            if (pc.write_radiance != 0u) imageStore(screen_radiance, ivec2(ij), vec4(L, 1.0));
            imageStore(screen_display, ivec2(ij), uvec4(pack_display(display_rgb(L, frame.exposure), pc.bgra != 0u)));
        } else {
            vec3 second = at_second_footprint(L);
            uvec2 packed = pack_level(L * frame.exposure);
            if (pc.detail_spacing > 0.0) packed = with_detail(packed, texture_detail(L, second));
            imageStore(level_color, ivec2(ij.x, ij.y - pc.store_row0), uvec4(packed, 0u, 0u));
            if (pc.write_prefiltered != 0u) {
                // The second footprint is the level's own where it is the coarser of the two.
                vec3 own = pc.detail_spacing > pc.cone_spacing ? second : L;
                imageStore(level_prefiltered, ivec2(ij), uvec4(pack_level(own * frame.exposure), 0u, 0u));
            }
        }
        if (pc.write_geo != 0u) {
            uint object = info.triangle == NO_HIT ? GEO_MISS : object_keys[info.triangle];
            imageStore(level_geo, ivec2(ij), uvec4(pack_geo(object, info.normal, info.depth), 0u, 0u));
        }
        if (pc.record_hits != 0u) {
            hits[ij.y * pc.dims.x + ij.x] = vec4(info.depth, encode_normal(info.normal), info.material);
        }
    }
    add_counters(pc.counter, has_sample ? g_rays : 0u, has_sample ? 1u : 0u);
}
