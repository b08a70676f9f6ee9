// The BVH back-end of the trace interface (trace_api.glsl) for the compute path: a stack
// traversal of the CPU-built 4-wide BVH with the watertight ray/triangle test.
//
// Include after common.glsl and trace_api.glsl. It binds set 0, BINDING_BVH_NODES (the wide nodes
// of src/accel/bvh/wide.rs, encoding at BvhWideNode in common.glsl) and BINDING_BVH_TRIS (the
// triangles in BVH order, p0.w holding the original index's bits, p1.w the TRI_MASKED flag's).
// Every step here mirrors src/accel/bvh/wide.rs (`WideBvh::traverse`), src/accel/bvh/traversal.rs
// (`TraversalRay::slab`) and src/accel/watertight.rs (`WatertightRay::new`, `intersect`), so that
// the CPU twin predicts the GPU to float rounding, node visits included. The one deliberate
// difference: the watertight test has no double-precision re-evaluation of an edge function that
// is exactly 0 (doubles are slow or absent on GPUs). A ray through an edge then counts for both
// triangles instead of for the side the exact sign picks; it is watertight either way, and only
// which of two equal-t triangles wins can differ from the CPU.
//
// The empty scene is a root whose four slots are empty; the host still binds a non-empty
// triangle buffer (one dummy triangle) then. A wide node pushes at most three children and a path
// has at most 32 wide interior nodes (the binary tree's depth cap, halved), so the stack of
// BVH_WIDE_STACK entries never overflows for a built tree.
#ifndef TRISAMPLE_TRACE_BVH_GLSL
#define TRISAMPLE_TRACE_BVH_GLSL

layout(std430, set = 0, binding = BINDING_BVH_NODES) readonly buffer BvhNodes {
    BvhWideNode bvh_nodes[];
};
layout(std430, set = 0, binding = BINDING_BVH_TRIS) readonly buffer BvhTris {
    Triangle bvh_tris[];
};

// 1 + 5 ulps: widens the far distance over the rounding of the slab distances, of the reciprocal
// (2.5 ulp on Vulkan) and of the triangle's t (Ize, "Robust BVH Ray Traversal", JCGT 2013).
const float BVH_ROBUST = 1.0000006;
const float BVH_FLT_MAX = 3.402823466e38;
const float BVH_FLT_MIN = 1.175494351e-38;

// A ray prepared for traversal. A "flat" axis has a zero (or subnormal) direction component: its
// reciprocal would be infinite and 0 * inf a NaN, so inv is 0 there, pad lifts the far distance
// out of the way, and the slab becomes all-or-nothing (origin inside it or not).
struct BvhRay {
    vec3 org;
    vec3 inv;
    vec3 pad;
    bvec3 flat_axis;
    bool has_flat;
    int kx;      // watertight permutation: kz is the axis of the largest |dir| component,
    int ky;      // kx and ky swapped when dir[kz] < 0 to keep the winding
    int kz;
    vec3 shear;  // (dir[kx] / dir[kz], dir[ky] / dir[kz], 1 / dir[kz])
};

BvhRay bvh_make_ray(vec3 org, vec3 dir) {
    BvhRay r;
    r.org = org;
    r.flat_axis = not(greaterThanEqual(abs(dir), vec3(BVH_FLT_MIN)));
    r.has_flat = any(r.flat_axis);
    r.inv = mix(vec3(1.0) / dir, vec3(0.0), r.flat_axis);
    r.pad = mix(vec3(0.0), vec3(BVH_FLT_MAX), r.flat_axis);
    vec3 a = abs(dir);
    int kz = 0;
    if (a.y > a[kz]) kz = 1;
    if (a.z > a[kz]) kz = 2;
    int kx = (kz + 1) % 3;
    int ky = (kx + 1) % 3;
    if (dir[kz] < 0.0) {
        int t = kx;
        kx = ky;
        ky = t;
    }
    r.kx = kx;
    r.ky = ky;
    r.kz = kz;
    r.shear = vec3(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]);
    return r;
}

// The four decoded planes of one axis and side, child k's from byte k of q: origin + q * step,
// `precise` so that no multiply-add fuses them (quantize.rs checks the planes in exactly this
// arithmetic, which keeps every decoded box around its child's exact one).
vec4 bvh_planes(float origin, uint q, float step) {
    precise vec4 p = origin + vec4((uvec4(q) >> uvec4(0u, 8u, 16u, 24u)) & 255u) * step;
    return p;
}

// Slab tests of a wide node's four child boxes clipped to (0, tbest], one component per child
// (the four-at-once form of TraversalRay::slab): tnear receives the entry distances, and a
// component of the result is true where that child is hit (never for an empty slot).
bvec4 bvh_children(BvhRay r, BvhWideNode n, float tbest, out vec4 tnear) {
    uvec3 e = (uvec3(n.scale_exp) >> uvec3(0u, 8u, 16u)) & 255u;
    vec3 s = uintBitsToFloat(e << 23u);
    vec4 lo_x = bvh_planes(n.origin.x, n.q_lo.x, s.x);
    vec4 lo_y = bvh_planes(n.origin.y, n.q_lo.y, s.y);
    vec4 lo_z = bvh_planes(n.origin.z, n.q_lo.z, s.z);
    vec4 hi_x = bvh_planes(n.origin.x, n.q_hi.x, s.x);
    vec4 hi_y = bvh_planes(n.origin.y, n.q_hi.y, s.y);
    vec4 hi_z = bvh_planes(n.origin.z, n.q_hi.z, s.z);
    vec4 x0 = (lo_x - r.org.x) * r.inv.x;
    vec4 x1 = (hi_x - r.org.x) * r.inv.x;
    vec4 y0 = (lo_y - r.org.y) * r.inv.y;
    vec4 y1 = (hi_y - r.org.y) * r.inv.y;
    vec4 z0 = (lo_z - r.org.z) * r.inv.z;
    vec4 z1 = (hi_z - r.org.z) * r.inv.z;
    tnear = max(max(min(x0, x1), min(y0, y1)), max(min(z0, z1), vec4(0.0)));
    vec4 tfar = min(min(max(x0, x1) + r.pad.x, max(y0, y1) + r.pad.y), min(max(z0, z1) + r.pad.z, vec4(tbest)));
    uvec4 hit = uvec4(not(greaterThan(tnear, tfar * BVH_ROBUST))) & uvec4(notEqual(n.child, uvec4(BVH_WIDE_EMPTY)));
    if (r.has_flat) {
        // On a flat axis the slab is all-or-nothing: out where the origin lies outside it.
        uvec4 out_x = uvec4(greaterThan(max(lo_x - r.org.x, r.org.x - hi_x), vec4(0.0))) * uint(r.flat_axis.x);
        uvec4 out_y = uvec4(greaterThan(max(lo_y - r.org.y, r.org.y - hi_y), vec4(0.0))) * uint(r.flat_axis.y);
        uvec4 out_z = uvec4(greaterThan(max(lo_z - r.org.z, r.org.z - hi_z), vec4(0.0))) * uint(r.flat_axis.z);
        hit &= uvec4(1u) - (out_x | out_y | out_z);
    }
    return bvec4(hit);
}

// Sorts two keys in place, the lesser first.
void bvh_order(inout uint a, inout uint b) {
    uint lo = min(a, b);
    b = max(a, b);
    a = lo;
}

// Watertight ray/triangle test (Woop, Benthin, Wald, JCGT 2013), both-sided. On a hit with t in
// (0, tmax), tb = (t, b1, b2). `precise` keeps the compiler from fusing multiply-adds: the
// shared-edge guarantee needs an edge's function to come out bit-identical (or exactly negated)
// from both of its triangles.
bool bvh_triangle(BvhRay r, vec3 p0, vec3 p1, vec3 p2, float tmax, out vec3 tb) {
    precise vec3 a = p0 - r.org;
    precise vec3 b = p1 - r.org;
    precise vec3 c = p2 - r.org;
    precise float ax = a[r.kx] - r.shear.x * a[r.kz];
    precise float ay = a[r.ky] - r.shear.y * a[r.kz];
    precise float bx = b[r.kx] - r.shear.x * b[r.kz];
    precise float by = b[r.ky] - r.shear.y * b[r.kz];
    precise float cx = c[r.kx] - r.shear.x * c[r.kz];
    precise float cy = c[r.ky] - r.shear.y * c[r.kz];
    precise float u = cx * by - cy * bx;
    precise float v = ax * cy - ay * cx;
    precise float w = bx * ay - by * ax;
    // Mixed signs: outside an edge. Zero counts as inside, so shared edges are hit.
    if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return false;
    precise float det = u + v + w;
    if (det == 0.0) return false;
    precise float tt = u * (r.shear.z * a[r.kz]) + v * (r.shear.z * b[r.kz])
        + w * (r.shear.z * c[r.kz]);
    float rcp = 1.0 / det;
    float t = tt * rcp;
    if (!(t > 0.0 && t < tmax)) return false;
    tb = vec3(t, v * rcp, w * rcp);
    return true;
}

// Pushes a child word and its entry distance (a macro: a function would copy the arrays). Never
// overflows for a built tree; the guard only keeps a malformed one from writing past the stack.
#define BVH_PUSH(e, t) if (sp < uint(BVH_WIDE_STACK)) { stack_entry[sp] = (e); stack_t[sp] = (t); sp++; }
// Pops the next entry that may still hold a closer hit into `entry`; `found` says whether there
// was one (a macro for the same reason).
#define BVH_POP(found) found = false; while (sp > 0u) { sp--; if (stack_t[sp] <= hit.t * BVH_ROBUST) { entry = stack_entry[sp]; found = true; break; } }

// Closest hit (least t, then least original index, so the answer does not depend on the visiting
// order) or, with any_hit, the first hit found. A miss has triangle NO_HIT and t = tmax.
Hit bvh_traverse(vec3 origin, vec3 dir, float tmax, bool any_hit) {
    Hit hit = Hit(tmax, NO_HIT, vec2(0.0));
    BvhRay r = bvh_make_ray(origin, dir);
    uint stack_entry[BVH_WIDE_STACK];
    float stack_t[BVH_WIDE_STACK];
    uint sp = 0u;
    uint entry = 0u;  // the root
    while (true) {
        // Wide nodes until this ray stands at a leaf ("while-while", Aila and Laine 2009): the
        // rays of a SIMD group then test their leaves' triangles together.
        bool alive = true;
        while (alive && (entry & BVH_WIDE_LEAF) == 0u) {
            BvhWideNode n = bvh_nodes[entry];
            if (COUNT_TRAVERSAL) g_node_visits++;
            vec4 tnear;
            bvec4 h = bvh_children(r, n, hit.t, tnear);
            // Keys: the entry distance's bits (monotonic for t >= 0, -0 read as 0) with the slot in
            // the two low bits, so they are distinct and sort nearest first (within 3 ulps: by slot);
            // a miss sorts last.
            uvec4 bits = mix(uvec4(0u), floatBitsToUint(tnear), greaterThan(tnear, vec4(0.0)));
            uvec4 keys = mix(uvec4(BVH_WIDE_EMPTY), (bits & ~3u) | uvec4(0u, 1u, 2u, 3u), h);
            bvh_order(keys.x, keys.y);
            bvh_order(keys.z, keys.w);
            bvh_order(keys.x, keys.z);
            bvh_order(keys.y, keys.w);
            bvh_order(keys.y, keys.z);
            uint m = uint(h.x) + uint(h.y) + uint(h.z) + uint(h.w);
            if (m > 0u) {
                // Go to the nearest, stack the others farthest first.
                if (m > 3u) BVH_PUSH(n.child[keys.w & 3u], tnear[keys.w & 3u]);
                if (m > 2u) BVH_PUSH(n.child[keys.z & 3u], tnear[keys.z & 3u]);
                if (m > 1u) BVH_PUSH(n.child[keys.y & 3u], tnear[keys.y & 3u]);
                entry = n.child[keys.x & 3u];
                continue;
            }
            BVH_POP(alive);
        }
        if (!alive) break;
        uint first = entry & BVH_WIDE_FIRST_MASK;
        uint end = first + ((entry >> BVH_WIDE_COUNT_SHIFT) & 15u) + 1u;
        for (uint k = first; k < end; k++) {
            Triangle tri = bvh_tris[k];
            if (COUNT_TRAVERSAL) g_triangle_tests++;
            vec3 tb;
            if (!bvh_triangle(r, tri.p0.xyz, tri.p1.xyz, tri.p2.xyz, tmax, tb)) continue;
            uint id = floatBitsToUint(tri.p0.w);
            if (!(hit.triangle == NO_HIT || tb.x < hit.t || (tb.x == hit.t && id < hit.triangle))) continue;
            // The leaf test of alpha masks: a masked triangle counts only where it is opaque.
            if (FEATURE_ALPHA_MASK && (floatBitsToUint(tri.p1.w) & TRI_MASKED) != 0u && !alpha_pass(id, tb.yz)) {
                continue;
            }
            hit = Hit(tb.x, id, tb.yz);
            if (any_hit) return hit;
        }
        bool more;
        BVH_POP(more);
        if (!more) break;
    }
    return hit;
}

Hit trace(vec3 origin, vec3 dir, float tmax) {
    return bvh_traverse(origin, dir, tmax, false);
}

bool occluded(vec3 origin, vec3 dir, float tmax) {
    return bvh_traverse(origin, dir, tmax, true).triangle != NO_HIT;
}

#endif
