#version 450
#extension GL_GOOGLE_include_directive : require
// DiffPool's softmax over the points (PyTorch dim 2): for each row r = (b, k) of length L,
//   s[r, i] = exp(z[r, i] − max_i z[r, ·]) / Σ_i exp(z[r, i] − max)
// One workgroup per row; deterministic tree max and sum.
// z is also overwritten in place with e = exp(z − max) and the normalizer Σ e (compensated sum)
// goes to binding 2, so the pooling product can take the unnormalized e and divide once (matmul_compensated_divided): rounding s = e/Σe first and then
// multiplying costs most of the accuracy later stages need (docs/architecture.md).
// Bindings:
//   0 z     R×L (R = B·K rows, contiguous); e on return
//   1 s     R×L   output
//   2 norm  R     output, Σ_i e[r, i]
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) buffer Z { float z[]; };
layout(set = 0, binding = 2) writeonly buffer Norm { float norm[]; };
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
  // Neumaier-compensated partial sums; the partial and its error both go through the tree.
  precise float sum = 0.0, err = 0.0;
  for (uint i = lid; i < pc.len; i += WG) {
    precise float e = exp(z[base + i] - m);
    precise float t = sum + e;
    err += abs(sum) >= e ? (sum - t) + e : (e - t) + sum;
    sum = t;
  }
  const vec4 total = workgroup_sum(vec4(sum, err, 0, 0));
  precise float full = total.x + total.y;
  const float inv = 1.0 / full;
  for (uint i = lid; i < pc.len; i += WG) {
    const float e = exp(z[base + i] - m);
    s[base + i] = e * inv;
    z[base + i] = e;
  }
  if (lid == 0u) norm[gl_WorkGroupID.x] = full;
}
