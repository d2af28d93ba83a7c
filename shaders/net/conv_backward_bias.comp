#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: conv1x1 backward (the bias gradient): layers/pointwise_ops.cpp; CPU reference
//   host/reference/conv1x1.cpp.
// Bias gradient of a 1×1 convolution out[b] = W in[b] + bias:
//   d_bias[c] = Σ_{b,i} d_out[b, c, i]
// One workgroup per output channel; deterministic tree sum. Overwrites d_bias.
// Bindings:
//   0 d_out   B×C×L
//   1 d_bias  C   output
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer DOut { float d_out[]; };
layout(set = 0, binding = 1) writeonly buffer DBias { float d_bias[]; };

layout(push_constant) uniform Push {
  uint batch;     // B
  uint channels;  // C
  uint len;       // L
} pc;

#include "net/workgroup_sum.glsl"

void main() {
  const uint c = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  const uint m = pc.batch * pc.len;
  float s = 0.0;
  for (uint j = lid; j < m; j += WG) {
    const uint b = j / pc.len;
    s += d_out[(b * pc.channels + c) * pc.len + (j - b * pc.len)];
  }
  s = workgroup_sum(vec4(s, 0, 0, 0)).x;
  if (lid == 0u) d_bias[c] = s;
}
