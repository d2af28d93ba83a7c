// Deterministic workgroup sums for the network kernels: every invocation contributes one vec4,
// and a fixed binary tree over shared memory adds them, so the same inputs give bit-identical
// totals run after run (no atomics, no dependence on scheduling). Requires WG, the workgroup size
// (constant_id 0, local_size_x_id 0), to be a power of two; the host picks it within the device
// limits. Every invocation of the workgroup must call it (it contains barriers).
#ifndef OANET_WORKGROUP_SUM_GLSL
#define OANET_WORKGROUP_SUM_GLSL

#include "common/compensated.glsl"

shared vec4 wg_sum_scratch[WG];  // one partial per invocation

// Returns the workgroup's total of |v| to every invocation.
vec4 workgroup_sum(vec4 v) {
  const uint lid = gl_LocalInvocationID.x;
  wg_sum_scratch[lid] = v;
  barrier();
  for (uint half_size = WG / 2u; half_size > 0u; half_size >>= 1u) {
    if (lid < half_size) wg_sum_scratch[lid] += wg_sum_scratch[lid + half_size];
    barrier();
  }
  const vec4 total = wg_sum_scratch[0];
  barrier();  // the scratch may be reused by the next call
  return total;
}

// Returns the workgroup's total of the float pairs |v| = hi + lo as a pair, every addition of the
// tree error-free (TwoSum of the hi parts, the lo parts and the error added), so a compensated
// partial keeps its accuracy through the tree: the plain tree rounds log2(WG) times.
vec2 workgroup_sum_pair(vec2 v) {
  const uint lid = gl_LocalInvocationID.x;
  wg_sum_scratch[lid].xy = v;
  barrier();
  for (uint half_size = WG / 2u; half_size > 0u; half_size >>= 1u) {
    if (lid < half_size) {
      wg_sum_scratch[lid].xy = dot2_add(wg_sum_scratch[lid].xy, wg_sum_scratch[lid + half_size].xy);
    }
    barrier();
  }
  const vec2 total = wg_sum_scratch[0].xy;
  barrier();  // the scratch may be reused by the next call
  return total;
}

// Returns the workgroup's maximum of |v| to every invocation (same tree, same determinism).
float workgroup_max(float v) {
  const uint lid = gl_LocalInvocationID.x;
  wg_sum_scratch[lid].x = v;
  barrier();
  for (uint half_size = WG / 2u; half_size > 0u; half_size >>= 1u) {
    if (lid < half_size) {
      wg_sum_scratch[lid].x = max(wg_sum_scratch[lid].x, wg_sum_scratch[lid + half_size].x);
    }
    barrier();
  }
  const float total = wg_sum_scratch[0].x;
  barrier();
  return total;
}

#endif
