// The BVH back-end of the trace interface (trace_api.glsl) for the compute path: a stack
// traversal of the CPU-built BVH with the watertight ray/triangle test.
//
// Include after common.glsl and trace_api.glsl. It binds set 0, BINDING_BVH_NODES (the nodes of
// src/accel/bvh.rs, depth first) and BINDING_BVH_TRIS (the triangles in BVH order, p0.w holding
// the original index's bits, p1.w the TRI_MASKED flag's). Every step here mirrors src/accel/bvh.rs (`Bvh::traverse`,
// `TraversalRay::box_hit`) and src/accel/watertight.rs (`WatertightRay::new`, `intersect`), so
// that the CPU twin predicts the GPU to float rounding. The one deliberate difference: the
// watertight test has no double-precision re-evaluation of an edge function that is exactly 0
// (doubles are slow or absent on GPUs). A ray through an edge then counts for both triangles
// instead of for the side the exact sign picks; it is watertight either way, and only which of
// two equal-t triangles wins can differ from the CPU.
//
// Encoding (see BvhNode in common.glsl): count == 0 is an interior node, left child = index + 1,
// right child = left_or_first; count > 0 is a leaf of triangles [left_or_first, +count). The
// empty scene is a single node with count == 0 and left_or_first == 0 (no right child can be
// node 0); the host still binds a non-empty triangle buffer (one dummy triangle) in that case.
// The build caps root-to-leaf paths at 64 nodes, so at most 63 entries are ever stacked.
#ifndef TRISAMPLE_TRACE_BVH_GLSL
#define TRISAMPLE_TRACE_BVH_GLSL

layout(std430, set = 0, binding = BINDING_BVH_NODES) readonly buffer BvhNodes {
    BvhNode bvh_nodes[];
};
layout(std430, set = 0, binding = BINDING_BVH_TRIS) readonly buffer BvhTris {
    Triangle bvh_tris[];
};

#define BVH_STACK_SIZE 64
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

// Slab test of a node's box clipped to (0, tbest]; tnear receives the entry distance.
bool bvh_box(BvhRay r, vec3 bmin, vec3 bmax, float tbest, out float tnear) {
    vec3 t0 = (bmin - r.org) * r.inv;
    vec3 t1 = (bmax - r.org) * r.inv;
    vec3 tlo = min(t0, t1);
    vec3 thi = max(t0, t1) + r.pad;
    tnear = max(max(tlo.x, tlo.y), max(tlo.z, 0.0));
    float tfar = min(min(thi.x, thi.y), min(thi.z, tbest));
    if (tnear > tfar * BVH_ROBUST) return false;
    if (r.has_flat) {
        vec3 gap = max(bmin - r.org, r.org - bmax);
        if (any(mix(bvec3(false), greaterThan(gap, vec3(0.0)), r.flat_axis))) return false;
    }
    return true;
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

// Closest hit (least t, then least original index, so the answer does not depend on the visiting
// order) or, with any_hit, the first hit found. A miss has triangle NO_HIT and t = tmax.
Hit bvh_traverse(vec3 origin, vec3 dir, float tmax, bool any_hit) {
    Hit hit = Hit(tmax, NO_HIT, vec2(0.0));
    if (bvh_nodes[0].count == 0u && bvh_nodes[0].left_or_first == 0u) return hit;  // empty scene
    BvhRay r = bvh_make_ray(origin, dir);
    float troot;
    if (!bvh_box(r, bvh_nodes[0].bmin, bvh_nodes[0].bmax, tmax, troot)) return hit;

    uint stack_node[BVH_STACK_SIZE];
    float stack_t[BVH_STACK_SIZE];
    uint sp = 0u;
    uint node = 0u;
    while (true) {
        BvhNode n = bvh_nodes[node];
        if (COUNT_TRAVERSAL) g_node_visits++;
        if (n.count == 0u) {
            // Interior: test both children, go to the nearer, stack the farther.
            uint l = node + 1u;
            uint rr = n.left_or_first;
            float tl, tr;
            bool hl = bvh_box(r, bvh_nodes[l].bmin, bvh_nodes[l].bmax, hit.t, tl);
            bool hr = bvh_box(r, bvh_nodes[rr].bmin, bvh_nodes[rr].bmax, hit.t, tr);
            if (hl && hr) {
                bool left_first = tl <= tr;
                // Never overflows for a built tree (depth <= 64); the guard only keeps a
                // malformed one from writing past the stack.
                if (sp < uint(BVH_STACK_SIZE)) {
                    stack_node[sp] = left_first ? rr : l;
                    stack_t[sp] = left_first ? tr : tl;
                    sp++;
                }
                node = left_first ? l : rr;
                continue;
            }
            if (hl || hr) {
                node = hl ? l : rr;
                continue;
            }
        } else {
            for (uint k = n.left_or_first; k < n.left_or_first + n.count; k++) {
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
        }
        // Pop the next subtree that may still hold a closer hit.
        bool found = false;
        while (sp > 0u) {
            sp--;
            if (stack_t[sp] <= hit.t * BVH_ROBUST) {
                node = stack_node[sp];
                found = true;
                break;
            }
        }
        if (!found) break;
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
