// The ray chain of docs/ALGORITHM.md §4, shared by both trace back-ends: at each hit add emittance
// and direct light from the area lights (shadow rays on a fixed stratified pattern), the
// punctual lights (one shadow ray each) and the sky (shadow rays along fixed directions), then go
// on along the reflection and/or refraction direction, weighted by reflectance, transparency and
// Fresnel. The material's inputs come from its factors and maps (base colour, metallic-roughness,
// emissive, occlusion and normal textures, vertex colours), evaluated at the hit. Deterministic:
// every sample sees the same light pattern, so adaptive decisions see edges, not noise. Needs
// common.glsl, trace_api.glsl and one back-end's trace()/occluded().
#ifndef TRISAMPLE_SHADE_GLSL
#define TRISAMPLE_SHADE_GLSL

const float PI = 3.14159265358979;
// Textures: a fixed array (src/gpu/descriptors.rs SAMPLED_ARRAY_LEN) of 2D-array images, one per
// size × colour space × sampler (src/scene/textures.rs); unused slots hold a 1×1 white array.
#define MAX_TEXTURES 16

// Specialisation constants: what the scene's materials need (src/scene/features.rs). A pipeline
// for a scene without them compiles the paths out. (7, FEATURE_ALPHA_MASK, is in trace_api.glsl:
// the back-ends need it.)
layout(constant_id = 0) const bool FEATURE_REFLECTION = true;
layout(constant_id = 1) const bool FEATURE_REFRACTION = true;
layout(constant_id = 2) const bool FEATURE_GLOSSY = true;
layout(constant_id = 3) const bool FEATURE_PUNCTUAL = true;
layout(constant_id = 4) const bool FEATURE_TEXTURES = true;
layout(constant_id = 5) const bool FEATURE_MATERIAL_MAPS = true;
layout(constant_id = 6) const bool FEATURE_NORMAL_MAPS = true;
layout(constant_id = 8) const bool FEATURE_VERTEX_COLORS = true;
layout(constant_id = 9) const bool FEATURE_SKY = true;
// How many of the MAX_TEXTURES array images the scene uses: the cases beyond it are compiled out
// (each texture lookup is a switch over the arrays, inlined at every call site).
layout(constant_id = 10) const int TEXTURE_ARRAYS = MAX_TEXTURES;


// Deferred branches (the refraction or reflection not followed at once).
#define BRANCH_STACK 4
// A branch whose weight falls below this is not traced.
const float MIN_WEIGHT = 1e-3;

layout(std140, set = 0, binding = BINDING_FRAME) uniform FrameBlock { FrameUniforms frame; };
layout(std430, set = 0, binding = BINDING_TRIANGLES) readonly buffer Triangles { Triangle triangles[]; };
layout(std430, set = 0, binding = BINDING_SHADING) readonly buffer Shading { TriShading shading[]; };
layout(std430, set = 0, binding = BINDING_MATERIALS) readonly buffer Materials { Material materials[]; };
layout(std430, set = 0, binding = BINDING_LIGHTS) readonly buffer Lights { Light lights[]; };
layout(std430, set = 0, binding = BINDING_PUNCTUAL) readonly buffer Punctual { PunctualLightGpu punctual[]; };
layout(set = 0, binding = BINDING_TEXTURES) uniform sampler2DArray textures[MAX_TEXTURES];
layout(std430, set = 0, binding = BINDING_TRI_UVS) readonly buffer TriUvs { TriUv tri_uvs[]; };
layout(std430, set = 0, binding = BINDING_TRI_UVS1) readonly buffer TriUvs1 { TriUv tri_uvs1[]; };
layout(std430, set = 0, binding = BINDING_TRI_TANGENTS) readonly buffer TriTangents { TriVec4 tri_tangents[]; };
layout(std430, set = 0, binding = BINDING_TRI_COLORS) readonly buffer TriColors { TriVec4 tri_colors[]; };
layout(std430, set = 0, binding = BINDING_SKY) readonly buffer SkyBlock { SkyGpu sky; };

// Rays this invocation traced (primary, shadow and secondary), added to the counters at the end.
uint g_rays = 0u;

// Leaves a surface without hitting it again: an offset in float ulps that grows with the
// position's magnitude, and a small absolute one near the origin (Wächter & Binder, Ray Tracing
// Gems ch. 6). W&B's absolute part (1/65536 within 1/32 of the origin) is tuned for coordinates
// of order 1; here the origin is the eye, so every point of a small scene is "near the origin"
// and a fixed 1.5e-5 would lift shadow rays off a box 1e-4 m wide by a quarter of its size
// (acne and leaks, tests/extremes.rs, cornell_scaled_by_1e_minus_4). Both constants are
// therefore scaled by `scale`, the magnitude p was interpolated from (triangle_scale of its
// triangle): the rounding of p is a few ulps of that, so the offset stays ~128 of them at any
// scene size, and for a triangle of size 1 it is W&B's.
vec3 offset_ray(vec3 p, vec3 n, float scale) {
    float origin = scale * (1.0 / 32.0);
    float float_scale = scale * (1.0 / 65536.0);
    const float int_scale = 256.0;
    ivec3 of_i = ivec3(int_scale * n);
    vec3 p_i = vec3(intBitsToFloat(floatBitsToInt(p.x) + ((p.x < 0.0) ? -of_i.x : of_i.x)),
                    intBitsToFloat(floatBitsToInt(p.y) + ((p.y < 0.0) ? -of_i.y : of_i.y)),
                    intBitsToFloat(floatBitsToInt(p.z) + ((p.z < 0.0) ? -of_i.z : of_i.z)));
    return vec3(abs(p.x) < origin ? p.x + float_scale * n.x : p_i.x,
                abs(p.y) < origin ? p.y + float_scale * n.y : p_i.y,
                abs(p.z) < origin ? p.z + float_scale * n.z : p_i.z);
}

// Unit normal of a triangle. normalize(cross) squares the cross product's length (~edge⁴), which
// overflows f32 for edges beyond ~4e9 and underflows below ~1e-10 (the Cornell box scaled by
// 1e±12 turned half its walls black: tests/extremes.rs, cornell_scaled_by_1e12); dividing by the
// largest component first keeps it in range for any triangle whose cross product is a normal
// float.
vec3 triangle_normal(Triangle tri) {
    vec3 c = cross(tri.p1.xyz - tri.p0.xyz, tri.p2.xyz - tri.p0.xyz);
    float m = max(abs(c.x), max(abs(c.y), abs(c.z)));
    return m > 0.0 ? normalize(c / m) : vec3(0.0);
}

// The largest coordinate magnitude of a triangle's vertices: what a point interpolated from
// them is rounded relative to (offset_ray's `scale`).
float triangle_scale(Triangle tri) {
    vec3 m = max(abs(tri.p0.xyz), max(abs(tri.p1.xyz), abs(tri.p2.xyz)));
    return max(m.x, max(m.y, m.z));
}

Hit trace_counted(vec3 o, vec3 d, float tmax) {
    g_rays++;
    return trace(o, d, tmax);
}

bool occluded_counted(vec3 o, vec3 d, float tmax) {
    g_rays++;
    return occluded(o, d, tmax);
}

// What the shading of a hit needs to know about the surface.
struct Surface {
    vec3 p;          // hit point
    vec3 ng;         // geometric normal, facing the incoming ray
    vec3 ns;         // shading normal, on the same side as ng
    vec3 nv;         // interpolated vertex normal as the mesh gives it (not flipped)
    bool front;      // the ray arrived on the side the vertex normals point to
    float emit_cos;  // cosine between the emitter's normal and the outgoing direction (<= 0: dark side)
    uint material;
    float scale;     // triangle_scale of the hit triangle, for offset_ray
};

Surface surface_at(Hit h, vec3 d) {
    Triangle tri = triangles[h.triangle];
    TriShading sh = shading[h.triangle];
    float b0 = 1.0 - h.bary.x - h.bary.y;
    Surface s;
    s.p = b0 * tri.p0.xyz + h.bary.x * tri.p1.xyz + h.bary.y * tri.p2.xyz;
    s.scale = triangle_scale(tri);
    vec3 ng = triangle_normal(tri);
    vec3 ns = b0 * sh.n0.xyz + h.bary.x * sh.n1.xyz + h.bary.y * sh.n2.xyz;
    ns = dot(ns, ns) > 0.0 ? normalize(ns) : ng;
    s.nv = ns;
    s.front = dot(ns, d) < 0.0;
    s.emit_cos = -dot(ns, normalize(d));
    s.ng = dot(ng, d) < 0.0 ? ng : -ng;
    s.ns = dot(ns, s.ng) < 0.0 ? -ns : ns;
    s.material = floatBitsToUint(sh.n0.w);
    if ((floatBitsToUint(materials[s.material].emittance.w) & MATERIAL_EMITS_BOTH_SIDES) != 0u) {
        s.emit_cos = abs(s.emit_cos);
    }
    return s;
}

uint tri_flags(uint tri) {
    return floatBitsToUint(shading[tri].n1.w);
}

// Layer `layer` of texture array `slot` at uv with LOD lod_base + ½·log2(its texel count). Every
// array element is indexed by a constant (no dynamic-indexing feature needed).
#define TEX_CASE(i) case i: if (i < TEXTURE_ARRAYS) { vec2 sz = vec2(textureSize(textures[i], 0).xy); \
    c = textureLod(textures[i], vec3(uv, float(layer)), lod_base + 0.5 * log2(sz.x * sz.y)); } break;
vec4 sample_texture(int slot, int layer, vec2 uv, float lod_base) {
    vec4 c = vec4(1.0);
    switch (slot) {
        TEX_CASE(0) TEX_CASE(1) TEX_CASE(2) TEX_CASE(3) TEX_CASE(4) TEX_CASE(5) TEX_CASE(6) TEX_CASE(7)
        TEX_CASE(8) TEX_CASE(9) TEX_CASE(10) TEX_CASE(11) TEX_CASE(12) TEX_CASE(13) TEX_CASE(14) TEX_CASE(15)
        default: break;
    }
    return c;
}

// Where a hit is in texture space: both uv sets and their LOD bases.
struct TexCoords {
    vec2 uv0;
    vec2 uv1;
    float lod0;
    float lod1;
};

vec2 interp_uv(TriUv tu, vec2 bary) {
    float b0 = 1.0 - bary.x - bary.y;
    return b0 * tu.uv01.xy + bary.x * tu.uv01.zw + bary.y * tu.uv2_pad.xy;
}

// The LOD base of a triangle's uv set for a ray cone of width cone_width at the hit (Akenine-Möller
// et al., Ray Tracing Gems ch. 20):
//   LOD = log2(width / |cos θ|) − log2(texel_world_size),
//   texel_world_size = sqrt(triangle world area / (uv area · texel count)),
// the texel count being added by sample_texture. cone_width <= 0 samples level 0 (secondary rays).
float uv_lod(TriUv tu, Triangle tri, vec3 d, float cone_width) {
    if (cone_width <= 0.0) return -1e4;
    vec3 e1 = tri.p1.xyz - tri.p0.xyz, e2 = tri.p2.xyz - tri.p0.xyz;
    float m_len = max(max(abs(e1.x), abs(e1.y)), max(max(abs(e1.z), abs(e2.x)), max(abs(e2.y), abs(e2.z))));
    vec3 c = cross(e1 / m_len, e2 / m_len);   // scaled: no overflow for huge triangles
    float world_area = 0.5 * length(c) * m_len * m_len;
    vec2 a1 = tu.uv01.zw - tu.uv01.xy, a2 = tu.uv2_pad.xy - tu.uv01.xy;
    float uv_area = 0.5 * abs(a1.x * a2.y - a1.y * a2.x);
    float cos_t = abs(dot(normalize(c), normalize(d)));
    float width = cone_width / max(cos_t, 1e-4);
    return log2(width) - 0.5 * log2(max(world_area, 1e-30) / max(uv_area, 1e-30));
}

TexCoords tex_coords(uint tri, vec2 bary, vec3 d, float cone_width) {
    TexCoords tc;
    TriUv tu = tri_uvs[tri];
    Triangle t = triangles[tri];
    tc.uv0 = interp_uv(tu, bary);
    tc.lod0 = uv_lod(tu, t, d, cone_width);
    tc.uv1 = vec2(0.0);
    tc.lod1 = tc.lod0;
    if (FEATURE_MATERIAL_MAPS && (tri_flags(tri) & TRI_HAS_UV1) != 0u) {
        TriUv tu1 = tri_uvs1[tri];
        tc.uv1 = interp_uv(tu1, bary);
        tc.lod1 = uv_lod(tu1, t, d, cone_width);
    }
    return tc;
}

// A material's texture at the hit: its uv set, transform (KHR_texture_transform) and LOD.
vec4 sample_ref(TexRef r, TexCoords tc) {
    bool second = FEATURE_MATERIAL_MAPS && r.tex_coord == 1u;
    vec3 uv = vec3(second ? tc.uv1 : tc.uv0, 1.0);
    vec2 t = vec2(dot(r.row0.xyz, uv), dot(r.row1.xyz, uv));
    return sample_texture(r.slot, r.layer, t, (second ? tc.lod1 : tc.lod0) + r.lod_bias);
}

vec4 interp_vec4(TriVec4 v, vec2 bary) {
    return (1.0 - bary.x - bary.y) * v.v0 + bary.x * v.v1 + bary.y * v.v2;
}

// What the maps make of a material at a hit.
struct Inputs {
    vec3 base;       // base colour × texture × vertex colour
    float roughness;
    float reflectance;
    vec3 emission;
    float occlusion; // of the sky and ground light
};

// The base colour factor × vertex colour: the base colour before its texture.
vec3 untextured_base(Material m, Hit h) {
    vec3 base = m.base_color.rgb;
    if (FEATURE_VERTEX_COLORS && (tri_flags(h.triangle) & TRI_HAS_COLORS) != 0u) {
        base *= interp_vec4(tri_colors[h.triangle], h.bary).rgb;
    }
    return base;
}

// The base colour at hit h with the base-colour texture taken at another cone width (the texture
// metric's second footprint); `base` is what shade_inputs found, returned where nothing is mapped.
vec3 base_at_footprint(Material m, Hit h, vec3 d, float cone_width, vec3 base) {
    if (!FEATURE_TEXTURES || m.base_color_tex.slot < 0) return base;
    TexCoords tc = tex_coords(h.triangle, h.bary, d, cone_width);
    return untextured_base(m, h) * sample_ref(m.base_color_tex, tc).rgb;
}

// The material's inputs at hit h (ray direction d; cone_width as in uv_lod) and, with a normal
// map, the surface's shading normal bent by it.
Inputs shade_inputs(Material m, Hit h, vec3 d, float cone_width, inout Surface s) {
    Inputs in_;
    in_.roughness = m.roughness;
    in_.reflectance = m.reflectance;
    in_.emission = m.emittance.rgb;
    in_.occlusion = 1.0;
    in_.base = untextured_base(m, h);
    if (!FEATURE_TEXTURES) return in_;
    TexCoords tc = tex_coords(h.triangle, h.bary, d, cone_width);
    if (m.base_color_tex.slot >= 0) in_.base *= sample_ref(m.base_color_tex, tc).rgb;
    if (FEATURE_MATERIAL_MAPS) {
        if (m.metal_rough_tex.slot >= 0) {
            vec4 mr = sample_ref(m.metal_rough_tex, tc);
            in_.roughness = clamp(in_.roughness * mr.g, 0.0, 1.0);
            in_.reflectance = clamp(in_.reflectance * mr.b, 0.0, 1.0);
        }
        if (m.emissive_tex.slot >= 0) in_.emission *= sample_ref(m.emissive_tex, tc).rgb;
        if (m.occlusion_tex.slot >= 0) {
            in_.occlusion = 1.0 + m.occlusion_strength * (sample_ref(m.occlusion_tex, tc).r - 1.0);
        }
    }
    if (FEATURE_NORMAL_MAPS && m.normal_tex.slot >= 0 && (tri_flags(h.triangle) & TRI_HAS_TANGENTS) != 0u) {
        // glTF: bitangent = cross(normal, tangent.xyz) · tangent.w; the map's XY scaled by
        // normalTexture.scale. The tangent is made orthogonal to the interpolated normal.
        vec4 t4 = interp_vec4(tri_tangents[h.triangle], h.bary);
        vec3 n = s.nv;
        vec3 t = t4.xyz - n * dot(n, t4.xyz);
        if (dot(t, t) > 1e-12) {
            t = normalize(t);
            vec3 b = cross(n, t) * (t4.w < 0.0 ? -1.0 : 1.0);
            vec3 tn = sample_ref(m.normal_tex, tc).xyz * 2.0 - 1.0;
            tn.xy *= m.normal_scale;
            vec3 mapped = t * tn.x + b * tn.y + n * tn.z;
            if (dot(mapped, mapped) > 0.0) {
                mapped = normalize(mapped);
                s.ns = dot(mapped, s.ng) < 0.0 ? -mapped : mapped;
            }
        }
    }
    return in_;
}

// Whether a candidate hit on triangle `tri` at `bary` is opaque: its alpha (factor × base-colour
// texture at level 0 × vertex colour) reaches the material's cutoff. Opaque materials always are.
bool alpha_pass(uint tri, vec2 bary) {
    if (!FEATURE_ALPHA_MASK) return true;
    uint mi = floatBitsToUint(shading[tri].n0.w);
    if (materials[mi].alpha_mode != ALPHA_MASK) return true;
    float a = materials[mi].base_color.a;
    if (FEATURE_VERTEX_COLORS && (tri_flags(tri) & TRI_HAS_COLORS) != 0u) {
        a *= interp_vec4(tri_colors[tri], bary).a;
    }
    if (FEATURE_TEXTURES && materials[mi].base_color_tex.slot >= 0) {
        TexRef r = materials[mi].base_color_tex;
        vec2 uv = (FEATURE_MATERIAL_MAPS && r.tex_coord == 1u && (tri_flags(tri) & TRI_HAS_UV1) != 0u)
            ? interp_uv(tri_uvs1[tri], bary) : interp_uv(tri_uvs[tri], bary);
        vec3 uv1 = vec3(uv, 1.0);
        a *= sample_texture(r.slot, r.layer, vec2(dot(r.row0.xyz, uv1), dot(r.row1.xyz, uv1)), -1e4).a;
    }
    return a >= materials[mi].alpha_cutoff;
}

// What rays that leave the scene see.
// Matches Sky::radiance (src/scene/rig.rs): below the horizon it fades to the ground within a
// height of 0.3 (GROUND_FADE).
vec3 sky_radiance(vec3 dir) {
    float y = dot(normalize(dir), sky.up.xyz);
    return y >= 0.0 ? mix(sky.horizon.rgb, sky.zenith.rgb, sqrt(y))
                    : mix(sky.horizon.rgb, sky.ground.rgb, smoothstep(0.0, 0.3, -y));
}

vec3 background(vec3 dir) {
    return (FEATURE_SKY && sky.up.w > 1.5) ? sky_radiance(dir) : frame.background.rgb;
}

// The light whose power-CDF slice holds u (binary search).
uint find_light(float u) {
    uint lo = 0u, hi = frame.light_count - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (u < lights[mid].cdf_end) hi = mid; else lo = mid + 1u;
    }
    return lo;
}

// GGX (Trowbridge-Reitz) microfacet BRDF with Smith-Schlick G, without Fresnel (the caller's
// weight carries it); a = roughness².
float ggx_brdf(vec3 n, vec3 wo, vec3 wi, float a) {
    float cos_i = dot(n, wi), cos_o = dot(n, wo);
    if (cos_i <= 0.0 || cos_o <= 0.0) return 0.0;
    vec3 hv = normalize(wi + wo);
    float nh = max(dot(n, hv), 0.0);
    float dd = (nh * nh) * (a * a - 1.0) + 1.0;
    float D = a * a / (PI * dd * dd);
    float k = a / 2.0;
    float G = (cos_i / (cos_i * (1.0 - k) + k)) * (cos_o / (cos_o * (1.0 - k) + k));
    return D * G / (4.0 * cos_i * cos_o);
}

// Point k of the fixed stratified light pattern: stratum k of the power CDF picks the emitter and
// one coordinate on it, a golden-ratio sequence gives the other.
struct LightPoint {
    vec3 y;        // point on the emitter
    vec3 n;        // emitter normal (the side it emits to, unless both_sides)
    bool both_sides;
    vec3 le;       // emitted radiance
    float pdf;     // area density of choosing y
    float scale;   // triangle_scale of the emitter, for offset_ray
};

LightPoint light_point(uint k, uint count) {
    float u = (float(k) + 0.5) / float(count);
    float v = fract(0.5 + float(k) * 0.6180339887);
    Light light = lights[find_light(u)];
    float share = light.cdf_end - light.cdf_start;
    float su = sqrt(clamp((u - light.cdf_start) / share, 0.0, 1.0));
    Triangle tri = triangles[light.triangle];
    TriShading sh = shading[light.triangle];
    LightPoint lp;
    lp.y = (1.0 - su) * tri.p0.xyz + su * (1.0 - v) * tri.p1.xyz + su * v * tri.p2.xyz;
    lp.n = triangle_normal(tri);
    if (dot(lp.n, sh.n0.xyz) < 0.0) lp.n = -lp.n;
    uint mi = floatBitsToUint(sh.n0.w);
    lp.le = materials[mi].emittance.rgb;
    lp.both_sides = (floatBitsToUint(materials[mi].emittance.w) & MATERIAL_EMITS_BOTH_SIDES) != 0u;
    if (FEATURE_TEXTURES && FEATURE_MATERIAL_MAPS && materials[mi].emissive_tex.slot >= 0) {
        // A textured emitter emits what its texture shows at the light point (level 0).
        TexCoords tc = tex_coords(light.triangle, vec2(su * (1.0 - v), su * v), vec3(0.0, 0.0, 1.0), 0.0);
        lp.le *= sample_ref(materials[mi].emissive_tex, tc).rgb;
    }
    lp.pdf = share / light.area;
    lp.scale = triangle_scale(tri);
    return lp;
}

// The sky's direction k of `count` over the hemisphere above the horizon: uniform in solid
// angle, heights 1 − (k + ½)/count and golden-angle azimuths. Each stands for 2π/count sr.
vec3 sky_direction(uint k, uint count) {
    vec3 up = sky.up.xyz;
    vec3 t1 = normalize(abs(up.x) < 0.9 ? cross(up, vec3(1.0, 0.0, 0.0)) : cross(up, vec3(0.0, 1.0, 0.0)));
    vec3 t2 = cross(up, t1);
    float y = 1.0 - (float(k) + 0.5) / float(count);
    float r = sqrt(max(1.0 - y * y, 0.0));
    float phi = 2.0 * PI * fract(float(k) * 0.6180339887);
    return up * y + (t1 * cos(phi) + t2 * sin(phi)) * r;
}

// Irradiance on normal n from the ground's hemisphere of the sky (unshadowed): π·ground·(1 − n·up)/2.
vec3 ground_light(vec3 n) {
    if (!FEATURE_SKY || sky.up.w < 0.5) return vec3(0.0);
    return PI * sky.ground.rgb * 0.5 * (1.0 - dot(n, sky.up.xyz));
}

// What reaches a surface point directly, each light's shadow ray shared by both lobes.
struct Direct {
    vec3 diffuse;     // Σ E·V from emitters and punctual lights (the caller × albedo/π)
    vec3 glossy;      // Σ E·f_GGX·V from the same lights, seen from wo
    vec3 sky;         // Σ E·V from the sky's directions (the caller × occlusion × albedo/π)
    vec3 sky_glossy;  // Σ E·f_GGX·V from the sky's directions (the caller × occlusion)
};

// Direct light at p (normal n, offset_ray's `scale`), through one loop of shadow rays (one
// occluded() call site: every call site is a whole traversal once the shader is inlined):
// - emitters: frame.light_samples points of the fixed stratified pattern, Le·cos_x·cos_l / (r²·pdf)
//   averaged (area lights integrated over their area with the geometry term);
// - point lights I·cos θ / r² (times glTF's range window; r from the surface point itself, so the
//   ray offset does not bias 1/r²), directional lights E⊥·cos θ, one shadow ray each, exact up
//   to float rounding;
// - the sky: frame.light_samples fixed directions, L·cos θ·2π/count, for both lobes (a rough
//   metal reflects the sky through its GGX lobe; the mirror share sees it along the reflected ray).
// `want_diffuse` / `want_glossy` (GGX of `roughness` seen from wo) say which sums are needed; a
// light that adds to neither costs no ray.
Direct direct_light(vec3 p, vec3 n, float scale, vec3 wo, float roughness, bool want_diffuse, bool want_glossy) {
    Direct d;
    d.diffuse = vec3(0.0);
    d.glossy = vec3(0.0);
    d.sky = vec3(0.0);
    d.sky_glossy = vec3(0.0);
    uint n_emit = frame.light_count > 0u ? frame.light_samples : 0u;
    uint n_punct = FEATURE_PUNCTUAL ? frame.punctual_count : 0u;
    uint n_sky = (FEATURE_SKY && sky.up.w > 0.5) ? frame.light_samples : 0u;
    vec3 origin = offset_ray(p, n, scale);
    float a = max(roughness * roughness, 1e-3);
    for (uint i = 0u; i < n_emit + n_punct + n_sky; i++) {
        vec3 wi;         // unit direction to the light
        vec3 e;          // what the light gives before the receiver's cosine and visibility
        vec3 shadow_dir;
        float shadow_tmax;
        bool sky_ray = false;
        if (i < n_emit) {
            LightPoint lp = light_point(i, n_emit);
            vec3 w = lp.y - origin;
            float dist2 = dot(w, w);
            wi = w * inversesqrt(dist2);
            float cos_l = lp.both_sides ? abs(dot(lp.n, wi)) : -dot(lp.n, wi);
            if (cos_l <= 0.0) continue;
            e = lp.le * (cos_l / (dist2 * lp.pdf * float(n_emit)));
            vec3 target = offset_ray(lp.y, -wi, lp.scale);
            shadow_dir = target - origin;
            shadow_tmax = 1.0;
        } else if (i < n_emit + n_punct) {
            PunctualLightGpu light = punctual[i - n_emit];
            if (light.kind == PUNCTUAL_POINT) {
                vec3 w = light.vector - p;
                float dist2 = dot(w, w);
                if (dist2 <= 0.0) continue;
                float dist = sqrt(dist2);
                wi = w / dist;
                float falloff = 1.0 / dist2;
                if (light.range > 0.0) {
                    float x = dist / light.range;
                    float window = clamp(1.0 - x * x * x * x, 0.0, 1.0);
                    falloff *= window * window;
                }
                e = light.intensity * falloff;
                shadow_dir = light.vector - origin;
                shadow_tmax = 1.0;
            } else {
                wi = -light.vector;
                e = light.intensity;
                shadow_dir = wi;
                shadow_tmax = 1e30;
            }
        } else {
            uint k = i - n_emit - n_punct;
            wi = sky_direction(k, n_sky);
            e = sky_radiance(wi) * (2.0 * PI / float(n_sky));
            shadow_dir = wi;
            shadow_tmax = 1e30;
            sky_ray = true;
        }
        float cos_x = dot(n, wi);
        if (cos_x <= 0.0 || max(e.r, max(e.g, e.b)) <= 0.0) continue;
        float f = want_glossy ? ggx_brdf(n, wo, wi, a) : 0.0;
        if (!want_diffuse && f <= 0.0) continue;
        if (occluded_counted(origin, shadow_dir, shadow_tmax)) continue;
        if (sky_ray) {
            d.sky += e * cos_x;
            d.sky_glossy += e * (f * cos_x);
        } else {
            d.diffuse += e * cos_x;
            d.glossy += e * (f * cos_x);
        }
    }
    return d;
}

// Unpolarised Fresnel reflectance of a dielectric; eta = n_incident / n_transmitted.
float fresnel_dielectric(float cos_i, float eta) {
    float sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if (sin2_t >= 1.0) return 1.0; // total internal reflection
    float cos_t = sqrt(1.0 - sin2_t);
    float rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    float rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (rs * rs + rp * rp);
}

// What the first hit of a sample was, for the contrast metric's optional feature channels.
struct PrimaryInfo {
    float depth;     // distance to the first hit, -1 on a miss
    vec3 normal;     // shading normal of the first hit
    float material;  // material index, -1 on a miss
    uint triangle;   // world triangle of the first hit, NO_HIT on a miss
};

// The texture metric (level_trace.comp sets it before `radiance`): the cone angle of a second
// footprint at which the first hit's base-colour texture is also taken, 0 for none; `radiance`
// leaves in g_detail_delta what the first hit's diffuse radiance would gain with it. Diffuse
// only: the base colour scales it linearly, so the change is exact there. Not measured: the tint
// base colour gives a metal's reflection (a fully metallic hit has no diffuse term), emission,
// normal and metal-roughness maps.
float g_detail_spread = 0.0;
vec3 g_detail_delta = vec3(0.0);

struct Branch {
    vec3 o;
    vec3 d;
    vec3 weight;
    uint depth;
};

// The specular shares of a hit: the metal share tinted by base colour plus the dielectric's
// Fresnel reflection (spec), and the transmitted share (trans); eta for the refracted ray.
struct Specular {
    vec3 spec;
    vec3 trans;
    float eta;
};

Specular specular_shares(Surface s, Material m, Inputs in_, vec3 d) {
    vec3 wo = -normalize(d);
    float cos_i = clamp(dot(wo, s.ns), 0.0, 1.0);
    Specular sp;
    sp.eta = s.front ? 1.0 / m.ior : m.ior;
    float F = (FEATURE_REFRACTION && m.transparency > 0.0) ? fresnel_dielectric(cos_i, sp.eta) : 0.0;
    float dielectric = FEATURE_REFRACTION ? (1.0 - in_.reflectance) * m.transparency : 0.0;
    sp.spec = in_.reflectance * in_.base + vec3(dielectric * F);
    sp.trans = dielectric * (1.0 - F) * in_.base;
    return sp;
}

// Specular continuation of a hit: replaces `cur` with the reflected or refracted ray and defers
// the other one. Roughness r splits the specular share into the mirror ray (1 − r) and the GGX
// highlight (r, added by the caller). False when the chain ends here.
bool continue_chain(Surface s, Specular sp, float roughness, inout Branch cur, inout Branch stack[BRANCH_STACK], inout int top) {
    vec3 mirror_w = cur.weight * sp.spec * (1.0 - roughness);
    vec3 refract_w = cur.weight * sp.trans;
    bool deeper = cur.depth < frame.max_bounces;
    bool do_refl = deeper && max(mirror_w.r, max(mirror_w.g, mirror_w.b)) > MIN_WEIGHT;
    bool do_refr = FEATURE_REFRACTION && deeper && max(refract_w.r, max(refract_w.g, refract_w.b)) > MIN_WEIGHT;
    Branch refl = Branch(offset_ray(s.p, s.ns, s.scale), reflect(cur.d, s.ns), mirror_w, cur.depth + 1u);
    Branch refr = Branch(offset_ray(s.p, -s.ns, s.scale), refract(normalize(cur.d), s.ns, sp.eta), refract_w, cur.depth + 1u);
    if (do_refr && do_refl && top < BRANCH_STACK) {
        stack[top++] = refr;
        cur = refl;
        return true;
    }
    if (do_refl) {
        cur = refl;
        return true;
    }
    if (do_refr) {
        cur = refr;
        return true;
    }
    return false;
}

// Radiance along one camera ray: the ray chain with at most BRANCH_STACK deferred branches.
// `spread` is the primary ray's cone angle (radians) for texture LOD; secondary rays (reflection,
// refraction) sample textures at LOD 0.
vec3 radiance(vec3 origin, vec3 dir, float spread, out PrimaryInfo primary) {
    primary.depth = -1.0;
    primary.normal = vec3(0.0);
    primary.material = -1.0;
    primary.triangle = NO_HIT;
    g_detail_delta = vec3(0.0);
    Branch stack[BRANCH_STACK];
    int top = 0;
    Branch cur = Branch(origin, dir, vec3(1.0), 0u);
    vec3 L = vec3(0.0);
    bool first = true;
    for (;;) {
        Hit h = trace_counted(cur.o, cur.d, 1e30);
        bool go_on = false;
        if (h.triangle == NO_HIT) {
            L += cur.weight * background(cur.d);
        } else {
            Surface s = surface_at(h, cur.d);
            Material m = materials[s.material];
            Inputs in_ = shade_inputs(m, h, cur.d, first ? spread * h.t * length(cur.d) : 0.0, s);
            if (first) {
                primary.depth = h.t * length(cur.d);
                primary.normal = s.ns;
                primary.material = float(s.material);
                primary.triangle = h.triangle;
            }
            if (s.emit_cos > 0.0) L += cur.weight * in_.emission;
            float kd = (1.0 - in_.reflectance) * (1.0 - m.transparency);
            // The texture metric's base colour at the second footprint. A black texel at one
            // footprint may be grey at the other, so the diffuse term is then lit too (it adds
            // exactly 0 to L: only its shadow rays are extra).
            bool detail = first && g_detail_spread > 0.0 && kd > 0.0;
            vec3 other = detail ? base_at_footprint(m, h, cur.d, g_detail_spread * h.t * length(cur.d), in_.base) : in_.base;
            bool diffuse = kd > 0.0 && (dot(in_.base, in_.base) > 0.0 || dot(other, other) > 0.0);
            Specular sp;
            sp.spec = vec3(0.0);
            sp.trans = vec3(0.0);
            sp.eta = 1.0;
            if (FEATURE_REFLECTION || FEATURE_REFRACTION) sp = specular_shares(s, m, in_, cur.d);
            bool glossy = FEATURE_GLOSSY && in_.roughness > 0.0 && max(sp.spec.r, max(sp.spec.g, sp.spec.b)) > 0.0;
            if (diffuse || glossy) {
                Direct dl = direct_light(s.p, s.ns, s.scale, -normalize(cur.d), in_.roughness, diffuse, glossy);
                if (diffuse) {
                    vec3 ambient = in_.occlusion * (dl.sky + ground_light(s.ns));
                    L += cur.weight * kd * (in_.base / PI) * (dl.diffuse + ambient);
                    if (detail) g_detail_delta = kd * ((other - in_.base) / PI) * (dl.diffuse + ambient);
                }
                if (glossy) L += cur.weight * sp.spec * in_.roughness * (dl.glossy + in_.occlusion * dl.sky_glossy);
            }
            if (FEATURE_REFLECTION || FEATURE_REFRACTION) {
                go_on = continue_chain(s, sp, in_.roughness, cur, stack, top);
            }
        }
        first = false;
        if (!go_on) {
            if (top == 0) break;
            cur = stack[--top];
        }
    }
    return L;
}

#endif
