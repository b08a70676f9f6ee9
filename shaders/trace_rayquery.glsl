// Trace back-end A: the TLAS of instances (one BLAS per mesh), traced with ray queries.
// An instance's custom index is the world index of its mesh's first triangle, so
// custom index + primitive index names the same world triangle the BVH back-end returns.
//
// Alpha masks: the BLAS of a mesh with an alpha-masked material is built without the OPAQUE
// geometry flag (src/accel/mod.rs), every other one with it. With FEATURE_ALPHA_MASK the rays are
// traced without gl_RayFlagsOpaqueEXT, so only masked triangles become candidates; the candidate
// loop confirms those that alpha_pass accepts. Without it every ray is opaque.
#extension GL_EXT_ray_query : require

layout(set = 0, binding = BINDING_TLAS) uniform accelerationStructureEXT tlas;

// Runs query q to the end, confirming the masked candidates that pass their alpha test (a macro:
// a rayQueryEXT cannot be passed to a function as inout).
#define RQ_RUN(q)                                                                                  \
    while (rayQueryProceedEXT(q)) {                                                                \
        if (FEATURE_ALPHA_MASK                                                                     \
            && rayQueryGetIntersectionTypeEXT(q, false) == gl_RayQueryCandidateIntersectionTriangleEXT) { \
            uint tri_ = uint(rayQueryGetIntersectionInstanceCustomIndexEXT(q, false) +            \
                             rayQueryGetIntersectionPrimitiveIndexEXT(q, false));                 \
            if (alpha_pass(tri_, rayQueryGetIntersectionBarycentricsEXT(q, false))) {            \
                rayQueryConfirmIntersectionEXT(q);                                                 \
            }                                                                                      \
        }                                                                                          \
    }

Hit trace(vec3 origin, vec3 dir, float tmax) {
    rayQueryEXT q;
    uint flags = FEATURE_ALPHA_MASK ? gl_RayFlagsNoneEXT : gl_RayFlagsOpaqueEXT;
    rayQueryInitializeEXT(q, tlas, flags, 0xff, origin, 0.0, dir, tmax);
    RQ_RUN(q);
    Hit h;
    h.t = tmax;
    h.triangle = NO_HIT;
    h.bary = vec2(0.0);
    if (rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionTriangleEXT) {
        h.t = rayQueryGetIntersectionTEXT(q, true);
        h.triangle = uint(rayQueryGetIntersectionInstanceCustomIndexEXT(q, true) +
                          rayQueryGetIntersectionPrimitiveIndexEXT(q, true));
        h.bary = rayQueryGetIntersectionBarycentricsEXT(q, true);
    }
    return h;
}

bool occluded(vec3 origin, vec3 dir, float tmax) {
    rayQueryEXT q;
    uint flags = (FEATURE_ALPHA_MASK ? gl_RayFlagsNoneEXT : gl_RayFlagsOpaqueEXT) | gl_RayFlagsTerminateOnFirstHitEXT;
    rayQueryInitializeEXT(q, tlas, flags, 0xff, origin, 0.0, dir, tmax);
    RQ_RUN(q);
    return rayQueryGetIntersectionTypeEXT(q, true) != gl_RayQueryCommittedIntersectionNoneEXT;
}
