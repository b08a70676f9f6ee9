// The ray chain of ALGORITHM.md §4, shared by both trace back-ends: at each hit add emittance
// and direct light from the area lights (shadow rays on a fixed stratified pattern) and the
// punctual lights (one shadow ray each), then go on along the reflection and/or refraction
// direction, weighted by reflectance, transparency and Fresnel. Deterministic: every sample sees the same light pattern, so adaptive decisions see
// edges, not noise. Needs common.glsl, trace_api.glsl and one back-end's trace()/occluded().
#ifndef TRISAMPLE_SHADE_GLSL
#define TRISAMPLE_SHADE_GLSL

const float PI = 3.14159265358979;
// Specialisation constants: what the scene's materials need (src/scene/features.rs). A pipeline
// for a scene without them compiles the paths out.
layout(constant_id = 0) const bool FEATURE_REFLECTION = true;
layout(constant_id = 1) const bool FEATURE_REFRACTION = true;
layout(constant_id = 2) const bool FEATURE_GLOSSY = true;
layout(constant_id = 3) const bool FEATURE_PUNCTUAL = true;
layout(constant_id = 4) const bool FEATURE_TEXTURES = true;

// Base-colour textures: a fixed array (src/gpu/descriptors.rs SAMPLED_ARRAY_LEN), unused slots
// hold a 1×1 white image; sampled trilinearly with REPEAT wrapping.
#define MAX_TEXTURES 16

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
layout(set = 0, binding = BINDING_TEXTURES) uniform sampler2D textures[MAX_TEXTURES];
layout(std430, set = 0, binding = BINDING_TRI_UVS) readonly buffer TriUvs { TriUv tri_uvs[]; };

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
    s.front = dot(ns, d) < 0.0;
    s.emit_cos = -dot(ns, normalize(d));
    s.ng = dot(ng, d) < 0.0 ? ng : -ng;
    s.ns = dot(ns, s.ng) < 0.0 ? -ns : ns;
    s.material = floatBitsToUint(sh.n0.w);
    return s;
}

// Texture `idx` at uv with LOD lod_base + ½·log2(its texel count). Every array element is indexed
// by a constant (no dynamic-indexing feature needed).
#define TEX_CASE(i) case i: { vec2 sz = vec2(textureSize(textures[i], 0)); \
    c = textureLod(textures[i], uv, lod_base + 0.5 * log2(sz.x * sz.y)); break; }
vec3 sample_texture(int idx, vec2 uv, float lod_base) {
    vec4 c = vec4(1.0);
    switch (idx) {
        TEX_CASE(0) TEX_CASE(1) TEX_CASE(2) TEX_CASE(3) TEX_CASE(4) TEX_CASE(5) TEX_CASE(6) TEX_CASE(7)
        TEX_CASE(8) TEX_CASE(9) TEX_CASE(10) TEX_CASE(11) TEX_CASE(12) TEX_CASE(13) TEX_CASE(14) TEX_CASE(15)
        default: break;
    }
    return c.rgb;
}

// The base colour of a hit: the material's factor times its texture (if any) at the hit's uv.
// Texture LOD from a ray cone (Akenine-Möller et al., Ray Tracing Gems ch. 20): `cone_width` is
// the cone's width at the hit (primary rays: distance × the pixel footprint's angle), so
//   LOD = log2(width / |cos θ|) − log2(texel_world_size),
//   texel_world_size = sqrt(triangle world area / (uv area · texel count)).
// cone_width <= 0 samples level 0 (secondary rays; see radiance()).
vec3 base_color_at(Material m, Hit h, vec3 d, float cone_width) {
    vec3 base = m.base_color.rgb;
    if (!FEATURE_TEXTURES || m.base_color_texture < 0) return base;
    TriUv tu = tri_uvs[h.triangle];
    float b0 = 1.0 - h.bary.x - h.bary.y;
    vec2 uv = b0 * tu.uv01.xy + h.bary.x * tu.uv01.zw + h.bary.y * tu.uv2_pad.xy;
    float lod_base = -1e4;
    if (cone_width > 0.0) {
        Triangle tri = triangles[h.triangle];
        vec3 e1 = tri.p1.xyz - tri.p0.xyz, e2 = tri.p2.xyz - tri.p0.xyz;
        float m_len = max(max(abs(e1.x), abs(e1.y)), max(max(abs(e1.z), abs(e2.x)), max(abs(e2.y), abs(e2.z))));
        vec3 c = cross(e1 / m_len, e2 / m_len);   // scaled: no overflow for huge triangles
        float world_area = 0.5 * length(c) * m_len * m_len;
        vec2 a1 = tu.uv01.zw - tu.uv01.xy, a2 = tu.uv2_pad.xy - tu.uv01.xy;
        float uv_area = 0.5 * abs(a1.x * a2.y - a1.y * a2.x);
        float cos_t = abs(dot(normalize(c), normalize(d)));
        float width = cone_width / max(cos_t, 1e-4);
        lod_base = log2(width) - 0.5 * log2(max(world_area, 1e-30) / max(uv_area, 1e-30));
    }
    return base * sample_texture(m.base_color_texture, uv, lod_base);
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
    vec3 n;        // emitter normal (the side it emits to)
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
    lp.le = materials[floatBitsToUint(sh.n0.w)].emittance.rgb;
    lp.pdf = share / light.area;
    lp.scale = triangle_scale(tri);
    return lp;
}

// Light from the emitters reaching p (normal n, offset_ray's `scale`) through the BRDF
// `brdf_kind`: 0 = Lambertian (returns Σ Le·G·V / pdf / N, the caller multiplies by albedo/π),
// 1 = GGX specular with roughness `roughness` seen from wo (returns Σ Le·f·G·V / pdf / N). Area
// lights are integrated over their area with the geometry term (cosines and 1/r²) and visibility.
vec3 light_from_emitters(vec3 p, vec3 n, float scale, vec3 wo, uint brdf_kind, float roughness) {
    uint count = frame.light_samples;
    if (frame.light_count == 0u || count == 0u) return vec3(0.0);
    vec3 origin = offset_ray(p, n, scale);
    float a = max(roughness * roughness, 1e-3);
    vec3 sum = vec3(0.0);
    for (uint k = 0u; k < count; k++) {
        LightPoint lp = light_point(k, count);
        vec3 w = lp.y - origin;
        float dist2 = dot(w, w);
        vec3 wi = w * inversesqrt(dist2);
        float cos_x = dot(n, wi);
        float cos_l = -dot(lp.n, wi);
        if (cos_x <= 0.0 || cos_l <= 0.0) continue;
        float f = 1.0;
        if (brdf_kind == 1u) {
            f = ggx_brdf(n, wo, wi, a);
            if (f <= 0.0) continue;
        }
        vec3 target = offset_ray(lp.y, -wi, lp.scale);
        if (occluded_counted(origin, target - origin, 1.0)) continue;
        sum += lp.le * (f * cos_x * cos_l / (dist2 * lp.pdf));
    }
    return sum / float(count);
}

// Light from the point and directional lights reaching p (normal n) through the BRDF
// `brdf_kind` (as light_from_emitters: 0 returns Σ E·V, the caller multiplies by albedo/π; 1
// returns Σ E·f_GGX·V seen from wo), E the irradiance: I·cosθ/r² for a point light (intensity I,
// times glTF's range window), E⊥·cosθ for a directional one. One shadow ray per light; no
// sampling, so the result is exact up to float rounding.
vec3 light_from_punctual(vec3 p, vec3 n, float scale, vec3 wo, uint brdf_kind, float roughness) {
    if (!FEATURE_PUNCTUAL) return vec3(0.0);
    vec3 origin = offset_ray(p, n, scale);
    float a = max(roughness * roughness, 1e-3);
    vec3 sum = vec3(0.0);
    for (uint i = 0u; i < frame.punctual_count; i++) {
        PunctualLightGpu light = punctual[i];
        vec3 wi;
        vec3 e;
        vec3 shadow_dir;
        float shadow_tmax;
        if (light.kind == PUNCTUAL_POINT) {
            // Distance from the surface point itself: the ray offset must not bias 1/r².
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
        float cos_x = dot(n, wi);
        if (cos_x <= 0.0 || max(e.r, max(e.g, e.b)) <= 0.0) continue;
        float f = 1.0;
        if (brdf_kind == 1u) {
            f = ggx_brdf(n, wo, wi, a);
            if (f <= 0.0) continue;
        }
        if (occluded_counted(origin, shadow_dir, shadow_tmax)) continue;
        sum += e * (f * cos_x);
    }
    return sum;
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

struct Branch {
    vec3 o;
    vec3 d;
    vec3 weight;
    uint depth;
};

// Specular continuation of a hit: adds the glossy highlight, then replaces `cur` with the
// reflected or refracted ray and defers the other one. False when the chain ends here.
bool continue_chain(Surface s, Material m, inout Branch cur, inout vec3 L, inout Branch stack[BRANCH_STACK], inout int top) {
    vec3 wo = -normalize(cur.d);
    float cos_i = clamp(dot(wo, s.ns), 0.0, 1.0);
    // Specular: the metal share tinted by base colour, plus the dielectric's Fresnel.
    float eta = s.front ? 1.0 / m.ior : m.ior;
    float F = (FEATURE_REFRACTION && m.transparency > 0.0) ? fresnel_dielectric(cos_i, eta) : 0.0;
    float dielectric = FEATURE_REFRACTION ? (1.0 - m.reflectance) * m.transparency : 0.0;
    vec3 spec = m.reflectance * m.base_color.rgb + vec3(dielectric * F);
    vec3 trans = dielectric * (1.0 - F) * m.base_color.rgb;
    // Roughness widens the lobe: its glossy share lights from the emitters (GGX), the rest
    // follows the mirror direction.
    if (FEATURE_GLOSSY && m.roughness > 0.0 && max(spec.r, max(spec.g, spec.b)) > 0.0) {
        vec3 direct = light_from_emitters(s.p, s.ns, s.scale, wo, 1u, m.roughness)
            + light_from_punctual(s.p, s.ns, s.scale, wo, 1u, m.roughness);
        L += cur.weight * spec * m.roughness * direct;
    }
    vec3 mirror_w = cur.weight * spec * (1.0 - m.roughness);
    vec3 refract_w = cur.weight * trans;
    bool deeper = cur.depth < frame.max_bounces;
    bool do_refl = deeper && max(mirror_w.r, max(mirror_w.g, mirror_w.b)) > MIN_WEIGHT;
    bool do_refr = FEATURE_REFRACTION && deeper && max(refract_w.r, max(refract_w.g, refract_w.b)) > MIN_WEIGHT;
    Branch refl = Branch(offset_ray(s.p, s.ns, s.scale), reflect(cur.d, s.ns), mirror_w, cur.depth + 1u);
    Branch refr = Branch(offset_ray(s.p, -s.ns, s.scale), refract(normalize(cur.d), s.ns, eta), refract_w, cur.depth + 1u);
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
    Branch stack[BRANCH_STACK];
    int top = 0;
    Branch cur = Branch(origin, dir, vec3(1.0), 0u);
    vec3 L = vec3(0.0);
    bool first = true;
    for (;;) {
        Hit h = trace_counted(cur.o, cur.d, 1e30);
        bool go_on = false;
        if (h.triangle == NO_HIT) {
            L += cur.weight * frame.background.rgb;
        } else {
            Surface s = surface_at(h, cur.d);
            Material m = materials[s.material];
            m.base_color.rgb = base_color_at(m, h, cur.d, first ? spread * h.t * length(cur.d) : 0.0);
            if (first) {
                primary.depth = h.t * length(cur.d);
                primary.normal = s.ns;
                primary.material = float(s.material);
                primary.triangle = h.triangle;
            }
            if (s.emit_cos > 0.0) L += cur.weight * m.emittance.rgb;
            float kd = (1.0 - m.reflectance) * (1.0 - m.transparency);
            if (kd > 0.0 && dot(m.base_color.rgb, m.base_color.rgb) > 0.0) {
                vec3 direct = light_from_emitters(s.p, s.ns, s.scale, vec3(0.0), 0u, 1.0)
                    + light_from_punctual(s.p, s.ns, s.scale, vec3(0.0), 0u, 1.0);
                L += cur.weight * kd * (m.base_color.rgb / PI) * direct;
            }
            if (FEATURE_REFLECTION || FEATURE_REFRACTION) {
                go_on = continue_chain(s, m, cur, L, stack, top);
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
