#version 450
#extension GL_GOOGLE_include_directive : require
// DiffPool's softmax over the points (PyTorch dim 2): for each row r = (b, k) of length L,
//   s[r, i] = exp(z[r, i] − max_i z[r, ·]) / Σ_i exp(z[r, i] − max)
// One workgroup per row; deterministic tree max and sum.
// Bindings:
//   0 z  R×L (R = B·K rows, contiguous)
//   1 s  R×L   output
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Z { float z[]; };
layout(set = 0, binding = 1) writeonly buffer S { float s[]; };

layout(push_constant) uniform Push {
  uint len;     // L
} pc;

#include "net/workgroup_sum.glsl"

void main() {
  const uint base = gl_WorkGroupID.x * pc.len;
  const uint lid = gl_LocalInvocationID.x;
  float m = -3.402823466e38;
  for (uint i = lid; i < pc.len; i += WG) m = max(m, z[base + i]);
  m = workgroup_max(m);
  float sum = 0.0;
  for (uint i = lid; i < pc.len; i += WG) sum += exp(z[base + i] - m);
  const float inv = 1.0 / workgroup_sum(vec4(sum, 0, 0, 0)).x;
  for (uint i = lid; i < pc.len; i += WG) s[base + i] = exp(z[base + i] - m) * inv;
}
