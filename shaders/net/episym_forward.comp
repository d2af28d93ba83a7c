#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: episym: layers/eight_point_ops.cpp; CPU reference host/geometry/episym.cpp;
//   docs/derivations/losses.md.
// Symmetric epipolar distance of every correspondence under its sample's E (row-major 9-vector),
// the residual fed to the next stage (unclamped, ε = 1e-15 as in the published torch code):
//   d = (x2ᵀ E x1)² · [1/((E x1)₀² + (E x1)₁² + ε) + 1/((Eᵀ x2)₀² + (Eᵀ x2)₁² + ε)]
// with x1 = (x1, y1, 1), x2 = (x2, y2, 1). x2ᵀ E x1 and the epipolar lines are compensated dot
// products (common/compensated.glsl): for an inlier x2ᵀ E x1 ≈ 0, and near the epipole the lines
// vanish, so plain float32 would lose most of their digits to cancellation. The rest is in float
// pairs (net/float_pair.glsl) and d rounded once, as the CPU reference's double computation is:
// the next stage sees this residual unnormalized, and the few largest values (points near the
// epipole) set its InstanceNorm statistics for every point.
// Bindings:
//   0 xs  B×N×4
//   1 e   B×9
//   2 d   B×N   output, samples pc.pitch apart
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Xs { float xs[]; };
layout(set = 0, binding = 1) readonly buffer E { float e[]; };
layout(set = 0, binding = 2) writeonly buffer D { float d[]; };

layout(push_constant) uniform Push {
  uint batch;   // B
  uint points;  // N
  float eps, eps_lo;  // ε as a float pair
  uint pitch;   // elements of d from one sample to the next (≥ N)
} pc;

#include "net/float_pair.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.batch * pc.points) return;
  const uint b = i / pc.points;
  const vec4 p = vec4(xs[4u * i], xs[4u * i + 1u], xs[4u * i + 2u], xs[4u * i + 3u]);
  float m[9];
  for (uint k = 0u; k < 9u; ++k) m[k] = e[9u * b + k];
  const vec2 r = epipolar_constraint_pair(p, m);
  // (E x1)_k = E_k0 x1 + E_k1 y1 + E_k2;  (Eᵀ x2)_l = E_0l x2 + E_1l y2 + E_2l.
  const vec2 l0 = dot3_pair(m[0], m[1], m[2], p.x, p.y);
  const vec2 l1 = dot3_pair(m[3], m[4], m[5], p.x, p.y);
  const vec2 k0 = dot3_pair(m[0], m[3], m[6], p.z, p.w);
  const vec2 k1 = dot3_pair(m[1], m[4], m[7], p.z, p.w);
  const vec2 eps = vec2(pc.eps, pc.eps_lo);
  const vec2 a = pair_add(pair_add(pair_mul(l0, l0), pair_mul(l1, l1)), eps);
  const vec2 c = pair_add(pair_add(pair_mul(k0, k0), pair_mul(k1, k1)), eps);
  const vec2 v = pair_mul(pair_mul(r, r), pair_add(pair_reciprocal(a), pair_reciprocal(c)));
  precise float rounded = v.x + v.y;
  d[b * pc.pitch + (i - b * pc.points)] = rounded;
}
