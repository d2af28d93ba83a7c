#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: eight_point backward: layers/eight_point_ops.cpp; CPU reference
//   host/geometry/eight_point.cpp; docs/derivations/eight_point.md.
// Backward of weights_forward followed by gram_forward, per point, for G = dL/dXwX:
//   dL/dw_i = X_i G X_iᵀ,    dL/dz_i = dL/dw_i · [z_i > 0] (1 − tanh² z_i)
// G arrives factored. The eigenvector backward gives G = sym(u eᵀ) = ½(u eᵀ + e uᵀ) exactly, with
// e the unit solution and u = 2 G e ⟂ e (host/geometry/eight_point.h), so
//   X_i G X_iᵀ = (X_i · u)(X_i · e):
// two 9-term dots instead of an 81-term quadratic form, which cancels catastrophically in float32
// for inliers (X_i · e ≈ 0 while |G| ~ 1/eigengap is large); X_i · e = x2ᵀ E x1 itself is a
// compensated dot product (common/compensated.glsl). Overwrites dz (the classification-loss gradient
// is added afterwards).
// Bindings:
//   0 xs      B×N×4
//   1 logits  B×N
//   2 d_gram  B×18: u (9), then e (9), per sample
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
#include "common/compensated.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.batch * pc.points) return;
  const uint b = i / pc.points;
  const float x1 = xs[4u * i], y1 = xs[4u * i + 1u], x2 = xs[4u * i + 2u], y2 = xs[4u * i + 3u];
  const float row[9] = float[9](x2 * x1, x2 * y1, x2, y2 * x1, y2 * y1, y2, x1, y1, 1.0);
  float xu = 0.0, e[9];
  for (uint j = 0u; j < 9u; ++j) {
    xu += row[j] * d_gram[18u * b + j];
    e[j] = d_gram[18u * b + 9u + j];
  }
  const float xe = epipolar_constraint(vec4(x1, y1, x2, y2), e);
  dz[i] = xu * xe * relu_tanh_derivative(logits[i]);
}
