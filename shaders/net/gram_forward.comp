#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: eight_point (XwX): layers/eight_point_ops.cpp; CPU reference
//   host/geometry/eight_point.cpp; docs/derivations/eight_point.md.
// The weighted eight-point Gram matrix of every sample, the only thing the host eigensolver needs:
//   X_i = [x2·x1, x2·y1, x2, y2·x1, y2·y1, y2, x1, y1, 1]    (row-major expansion of x2ᵀ E x1)
//   XwX[b] = Σ_i w_i X_iᵀ X_i   (9×9, symmetric),   nonzero[b] = #{i : w_i > 0}
// accumulated as float pairs (net/float_pair.glsl: every product of w_i X_ir X_ic and every sum
// error-free, through an error-free tree), so the host gets XwX to about 2⁻⁴⁰ and solves in double,
// as the CPU reference does: the next stage amplifies E's error ~10²× through the episym residual
// (docs/numerics.md, "Accuracy"), and a float32 XwX added a third to stage 0's E error there.
// One workgroup per sample, the 45 upper-triangle entries per invocation over a strided share of
// the points; WG × (45 · 8 + 4) bytes of shared memory, the host picks WG to fit the device.
// Bindings:
//   0 xs    B×N×4
//   1 w     B×N, samples pc.pitch apart
//   2 gram  B×163 float: the 81 entries of XwX row-major as hi, then their 81 lo parts, then the
//           non-zero count   output
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Xs { float xs[]; };
layout(set = 0, binding = 1) readonly buffer W { float w[]; };
layout(set = 0, binding = 2) writeonly buffer Gram { float gram[]; };

layout(push_constant) uniform Push {
  uint points;  // N
  uint pitch;   // elements of w from one sample to the next (≥ N)
} pc;

#include "net/float_pair.glsl"

const uint kEntries = 45u;  // upper triangle of 9×9, row by row
const uint kValues = 163u;  // per sample in |gram|
shared vec2 partial[kEntries][WG];
shared uint partial_count[WG];

void main() {
  const uint b = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  vec2 acc[kEntries];  // (sum, accumulated error)
  for (uint e = 0u; e < kEntries; ++e) acc[e] = vec2(0.0);
  uint nonzero = 0u;
  for (uint n = lid; n < pc.points; n += WG) {
    const uint p = b * pc.points + n;
    const float wi = w[b * pc.pitch + n];
    if (wi > 0.0) ++nonzero;
    const float x1 = xs[4u * p], y1 = xs[4u * p + 1u];
    const float x2 = xs[4u * p + 2u], y2 = xs[4u * p + 3u];
    const vec2 row[9] = vec2[9](two_product(x2, x1), two_product(x2, y1), vec2(x2, 0.0),
                                two_product(y2, x1), two_product(y2, y1), vec2(y2, 0.0),
                                vec2(x1, 0.0), vec2(y1, 0.0), vec2(1.0, 0.0));
    uint e = 0u;
    for (uint r = 0u; r < 9u; ++r) {
      const vec2 wr = pair_mul(vec2(wi, 0.0), row[r]);
      for (uint c = r; c < 9u; ++c) {
        acc[e] = dot2_add(acc[e], pair_mul(wr, row[c]));
        ++e;
      }
    }
  }
  for (uint e = 0u; e < kEntries; ++e) partial[e][lid] = acc[e];
  partial_count[lid] = nonzero;
  barrier();
  for (uint half_size = WG / 2u; half_size > 0u; half_size >>= 1u) {
    if (lid < half_size) {
      for (uint e = 0u; e < kEntries; ++e) {
        partial[e][lid] = dot2_add(partial[e][lid], partial[e][lid + half_size]);
      }
      partial_count[lid] += partial_count[lid + half_size];
    }
    barrier();
  }
  if (lid == 0u) {
    uint e = 0u;
    for (uint r = 0u; r < 9u; ++r) {
      for (uint c = r; c < 9u; ++c) {
        const vec2 v = two_sum(partial[e][0].x, partial[e][0].y);
        ++e;
        gram[kValues * b + 9u * r + c] = v.x;
        gram[kValues * b + 9u * c + r] = v.x;
        gram[kValues * b + 81u + 9u * r + c] = v.y;
        gram[kValues * b + 81u + 9u * c + r] = v.y;
      }
    }
    gram[kValues * b + 162u] = float(partial_count[0]);
  }
}
