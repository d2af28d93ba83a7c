#version 450
#extension GL_GOOGLE_include_directive : require
// Symmetric epipolar distance of every correspondence under its sample's E (row-major 9-vector),
// the residual fed to the next stage (unclamped, ε = 1e-15 as in the published torch code):
//   d = (x2ᵀ E x1)² · [1/((E x1)₀² + (E x1)₁² + ε) + 1/((Eᵀ x2)₀² + (Eᵀ x2)₁² + ε)]
// with x1 = (x1, y1, 1), x2 = (x2, y2, 1). x2ᵀ E x1 and the epipolar lines are compensated dot
// products (net/compensated.glsl): for an inlier x2ᵀ E x1 ≈ 0, and plain float32 would lose most
// of its digits to cancellation (the next stage sees this residual unnormalized).
// Bindings:
//   0 xs  B×N×4
//   1 e   B×9
//   2 d   B×N   output
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Xs { float xs[]; };
layout(set = 0, binding = 1) readonly buffer E { float e[]; };
layout(set = 0, binding = 2) writeonly buffer D { float d[]; };

layout(push_constant) uniform Push {
  uint batch;   // B
  uint points;  // N
  float eps;    // ε
} pc;

#include "net/compensated.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.batch * pc.points) return;
  const uint b = i / pc.points;
  const vec4 p = vec4(xs[4u * i], xs[4u * i + 1u], xs[4u * i + 2u], xs[4u * i + 3u]);
  float m[9];
  for (uint k = 0u; k < 9u; ++k) m[k] = e[9u * b + k];
  const float r = epipolar_constraint(p, m);
  // (E x1)_k = E_k0 x1 + E_k1 y1 + E_k2;  (Eᵀ x2)_l = E_0l x2 + E_1l y2 + E_2l.
  const float l0 = dot3_compensated(m[0], m[1], m[2], p.x, p.y);
  const float l1 = dot3_compensated(m[3], m[4], m[5], p.x, p.y);
  const float k0 = dot3_compensated(m[0], m[3], m[6], p.z, p.w);
  const float k1 = dot3_compensated(m[1], m[4], m[7], p.z, p.w);
  d[i] = r * r * (1.0 / (l0 * l0 + l1 * l1 + pc.eps) + 1.0 / (k0 * k0 + k1 * k1 + pc.eps));
}
