#version 450
#extension GL_GOOGLE_include_directive : require
// Backward of weights_forward followed by gram_forward, per point, for the gradient dL/dXwX
// (9×9, row-major, from the host's eight_point_backward; need not be symmetric):
//   dL/dw_i = X_i G X_iᵀ = Σ_{j,k} X_ij G_jk X_ik,    dL/dz_i = dL/dw_i · [z_i > 0] (1 − tanh² z_i)
// Overwrites dz (the classification-loss gradient is added afterwards).
// Bindings:
//   0 xs      B×N×4
//   1 logits  B×N
//   2 d_gram  B×81
//   3 dz      B×N   output
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Xs { float xs[]; };
layout(set = 0, binding = 1) readonly buffer Logits { float logits[]; };
layout(set = 0, binding = 2) readonly buffer DGram { float d_gram[]; };
layout(set = 0, binding = 3) writeonly buffer Dz { float dz[]; };

layout(push_constant) uniform Push {
  uint batch;   // B
  uint points;  // N
} pc;

#include "net/activations.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.batch * pc.points) return;
  const uint b = i / pc.points;
  const float x1 = xs[4u * i], y1 = xs[4u * i + 1u], x2 = xs[4u * i + 2u], y2 = xs[4u * i + 3u];
  const float row[9] = float[9](x2 * x1, x2 * y1, x2, y2 * x1, y2 * y1, y2, x1, y1, 1.0);
  float dw = 0.0;
  for (uint j = 0u; j < 9u; ++j) {
    float g_row = 0.0;
    for (uint k = 0u; k < 9u; ++k) g_row += d_gram[81u * b + 9u * j + k] * row[k];
    dw += row[j] * g_row;
  }
  dz[i] = dw * relu_tanh_derivative(logits[i]);
}
