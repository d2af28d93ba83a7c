#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: conv1x1 backward (the bias gradient): layers/pointwise_ops.cpp; CPU reference
//   host/reference/conv1x1.cpp.
// Bias gradient of a 1×1 convolution out[b] = W in[b] + bias:
//   d_bias[c] = Σ_{b,i} d_out[b, c, i]
// One workgroup per output channel; deterministic tree sum. Overwrites d_bias. QUADS = 1 (L a
// multiple of 4, d_out 16-byte aligned; the host checks): d_out is read as quads.
// The _texel twin reads d_out as a texel buffer (common/read_only_map.glsl).
// Bindings:
//   0 d_out   B×C×L
//   1 d_bias  C   output
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint QUADS = 0;
layout(local_size_x_id = 0) in;

#include "common/read_only_map.glsl"

READ_ONLY_MAP(d_out, 0)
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
  float s = 0.0;
  for (uint b = 0; b < pc.batch; ++b) {
    const uint first = (b * pc.channels + c) * pc.len, end = first + pc.len;
    if (QUADS == 1u) {
      for (uint q = first / 4u + lid; q < end / 4u; q += WG) {
        const vec4 v = QUAD(d_out, q);
        s += (v.x + v.y) + (v.z + v.w);
      }
    } else {
      for (uint i = first + lid; i < end; i += WG) s += ELEMENT(d_out, i);
    }
  }
  s = workgroup_sum(vec4(s, 0, 0, 0)).x;
  if (lid == 0u) d_bias[c] = s;
}
