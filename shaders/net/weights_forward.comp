#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: eight_point weights: layers/eight_point_ops.cpp; CPU reference host/geometry/weights.h;
//   docs/derivations/eight_point.md.
// The eight-point weights from the logits: w = relu(tanh(z)), in [0, 1), not normalized.
// Bindings:
//   0 logits  B×N
//   1 w       B×N   output
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Logits { float logits[]; };
layout(set = 0, binding = 1) writeonly buffer W { float w[]; };

layout(push_constant) uniform Push {
  uint count;  // B·N
} pc;

#include "net/activations.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i < pc.count) w[i] = relu_tanh(logits[i]);
}
