// Ray and sample counters: summed per workgroup in shared memory, then one atomic add per
// workgroup into a Counters slot (64-bit ray count as two words with carry).
#ifndef TRISAMPLE_COUNTERS_GLSL
#define TRISAMPLE_COUNTERS_GLSL

layout(std430, set = 0, binding = BINDING_COUNTERS) buffer CounterBlock { Counters counters[]; };

shared uint s_rays;
shared uint s_samples;
shared uint s_node_visits;
shared uint s_triangle_tests;

// Every invocation of the workgroup must call this exactly once (it contains barriers).
void add_counters(uint slot, uint rays, uint samples) {
    if (gl_LocalInvocationIndex == 0u) {
        s_rays = 0u;
        s_samples = 0u;
        s_node_visits = 0u;
        s_triangle_tests = 0u;
    }
    barrier();
    atomicAdd(s_rays, rays);
    atomicAdd(s_samples, samples);
    // Counted only for invocations whose rays count (the same condition as `rays`).
    if (COUNT_TRAVERSAL && rays > 0u) {
        atomicAdd(s_node_visits, g_node_visits);
        atomicAdd(s_triangle_tests, g_triangle_tests);
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        uint old = atomicAdd(counters[slot].rays_lo, s_rays);
        if (old + s_rays < old) atomicAdd(counters[slot].rays_hi, 1u);
        atomicAdd(counters[slot].samples, s_samples);
        atomicAdd(counters[slot].paths, s_samples);
        if (COUNT_TRAVERSAL) {
            old = atomicAdd(counters[slot].node_visits_lo, s_node_visits);
            if (old + s_node_visits < old) atomicAdd(counters[slot].node_visits_hi, 1u);
            old = atomicAdd(counters[slot].triangle_tests_lo, s_triangle_tests);
            if (old + s_triangle_tests < old) atomicAdd(counters[slot].triangle_tests_hi, 1u);
        }
    }
}

#endif
