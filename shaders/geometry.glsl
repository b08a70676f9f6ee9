// Geometry-aware decisions (`--metric geometry|both`): what a coarse sample's first hit
// was, packed in 8 bytes, and when two neighbours and the sample between them straddle a
// geometric edge. The host twin is src/sampling/geometry.rs; every comparison below is exact
// integer or correctly rounded float arithmetic (`precise`: no fused multiply-adds), so the host
// decides bit-for-bit alike on what the GPU stored.
#ifndef TRISAMPLE_GEOMETRY_GLSL
#define TRISAMPLE_GEOMETRY_GLSL

#define GEO_MISS 0xffffffffu
// A normal edge: neighbouring normals more than 25° apart (cos² 25° = 0.8214...).
const float GEO_NORMAL_COS2 = 0.82139380;
// A depth edge: the inverse distance of the sample departs from the mean of the pair's by more
// than 2 % of its own. Inverse distance is linear across a plane's image, so a plane seen at any
// angle gives no depth edge, and a curved surface one that shrinks with the spacing squared.
const float GEO_DEPTH_REL = 0.02;

// Octahedral encoding of a unit normal into two numbers in [-1, 1].
vec2 encode_normal(vec3 n) {
    float l1 = abs(n.x) + abs(n.y) + abs(n.z);
    if (l1 == 0.0) return vec2(0.0);
    vec2 p = n.xy / l1;
    if (n.z < 0.0) p = (1.0 - abs(p.yx)) * vec2(p.x >= 0.0 ? 1.0 : -1.0, p.y >= 0.0 ? 1.0 : -1.0);
    return p;
}

// (object key or GEO_MISS, octahedral normal as two snorm8 in the low half + inverse distance as
// a half float in the high half).
uvec2 pack_geo(uint object, vec3 normal, float distance) {
    if (object == GEO_MISS) return uvec2(GEO_MISS, 0u);
    uint n = packSnorm4x8(vec4(encode_normal(normalize(normal)), 0.0, 0.0)) & 0xffffu;
    return uvec2(object, n | (packHalf2x16(vec2(1.0 / distance, 0.0)) << 16));
}

// The octahedral normal in units of 1/127, unnormalised: exact small integers.
vec3 geo_normal(uvec2 g) {
    precise vec2 p = vec2(float(bitfieldExtract(int(g.y), 0, 8)), float(bitfieldExtract(int(g.y), 8, 8)));
    p = clamp(p, -127.0, 127.0);
    precise float z = 127.0 - abs(p.x) - abs(p.y);
    if (z < 0.0) p = (127.0 - abs(p.yx)) * vec2(p.x >= 0.0 ? 1.0 : -1.0, p.y >= 0.0 ? 1.0 : -1.0);
    return vec3(p, z);
}

float geo_inv_distance(uvec2 g) {
    return unpackHalf2x16(g.y >> 16).x;
}

bool normals_apart(vec3 a, vec3 b) {
    precise float d = a.x * b.x + a.y * b.y + a.z * b.z;
    precise float aa = a.x * a.x + a.y * a.y + a.z * a.z;
    precise float bb = b.x * b.x + b.y * b.y + b.z * b.z;
    precise float lhs = d * d;
    precise float rhs = GEO_NORMAL_COS2 * (aa * bb);
    return d < 0.0 || lhs < rhs;
}

// Sample c between neighbours a and b (a missing one stands in as c): another object (or a miss
// beside a hit), a normal more than 25° off, or a depth step.
bool geometric_edge(uvec2 c, uvec2 a, uvec2 b) {
    if (a.x != c.x || b.x != c.x) return true;
    if (c.x == GEO_MISS) return false;
    vec3 nc = geo_normal(c);
    if (normals_apart(nc, geo_normal(a)) || normals_apart(nc, geo_normal(b))) return true;
    precise float wc = geo_inv_distance(c);
    precise float mean = 0.5 * (geo_inv_distance(a) + geo_inv_distance(b));
    precise float step = abs(wc - mean);
    precise float limit = GEO_DEPTH_REL * wc;
    return step > limit;
}

#endif
