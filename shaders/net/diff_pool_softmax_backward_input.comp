#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: DiffPool (diff_pool): layers/diff_pool_layer.cpp; CPU reference
//   host/reference/diff_pool.cpp; docs/derivations/diff_pool.md.
// Backward of diff_pool_softmax_forward: dz[r, i] = s[r, i] · (ds[r, i] − Σ_j s[r, j] ds[r, j]).
// One workgroup per row; deterministic tree sum. Overwrites dz.
// Bindings:
//   0 s   R×L   the forward output
//   1 ds  R×L
//   2 dz  R×L   output
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer S { float s[]; };
layout(set = 0, binding = 1) readonly buffer Ds { float ds[]; };
layout(set = 0, binding = 2) writeonly buffer Dz { float dz[]; };

layout(push_constant) uniform Push {
  uint len;     // L
} pc;

#include "net/workgroup_sum.glsl"

void main() {
  const uint base = gl_WorkGroupID.x * pc.len;
  const uint lid = gl_LocalInvocationID.x;
  float dot_sds = 0.0;
  for (uint i = lid; i < pc.len; i += WG) dot_sds += s[base + i] * ds[base + i];
  dot_sds = workgroup_sum(vec4(dot_sds, 0, 0, 0)).x;
  for (uint i = lid; i < pc.len; i += WG) {
    dz[base + i] = s[base + i] * (ds[base + i] - dot_sds);
  }
}
