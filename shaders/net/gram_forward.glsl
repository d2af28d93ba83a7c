// The weighted eight-point Gram matrix of every sample, the only thing the host eigensolver needs
// (included by gram_forward.comp):
//   X_i = [x2·x1, x2·y1, x2, y2·x1, y2·y1, y2, x1, y1, 1]    (row-major expansion of x2ᵀ E x1)
//   XwX[b] = Σ_i w_i X_iᵀ X_i   (9×9, symmetric),   nonzero[b] = #{i : w_i > 0}
// The 45 upper-triangle entries are accumulated per invocation in float over a strided share of
// the points, then added by a fixed binary tree in shared memory (deterministic). The host solves
// in double; the parity groups are limited by the logits' float32 error, not by XwX (a float64
// accumulator made no measurable difference). One workgroup per sample; WG × (45 · 4 + 4) bytes
// of shared memory; the host picks WG so that this fits the device's limit.
// Bindings:
//   0 xs    B×N×4
//   1 w     B×N
//   2 gram  B×82 float: the 81 entries of XwX row-major, then the non-zero count   output
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Xs { float xs[]; };
layout(set = 0, binding = 1) readonly buffer W { float w[]; };
layout(set = 0, binding = 2) writeonly buffer Gram { float gram[]; };

layout(push_constant) uniform Push {
  uint points;  // N
} pc;

const uint kEntries = 45u;  // upper triangle of 9×9, row by row
shared float partial[kEntries][WG];
shared uint partial_count[WG];

void main() {
  const uint b = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  float acc[kEntries];
  for (uint e = 0u; e < kEntries; ++e) acc[e] = float(0);
  uint nonzero = 0u;
  for (uint n = lid; n < pc.points; n += WG) {
    const uint p = b * pc.points + n;
    const float wi = float(w[p]);
    if (w[p] > 0.0) ++nonzero;
    const float x1 = float(xs[4u * p]), y1 = float(xs[4u * p + 1u]);
    const float x2 = float(xs[4u * p + 2u]), y2 = float(xs[4u * p + 3u]);
    const float row[9] = float[9](x2 * x1, x2 * y1, x2, y2 * x1, y2 * y1, y2, x1, y1, float(1));
    uint e = 0u;
    for (uint r = 0u; r < 9u; ++r) {
      const float wr = wi * row[r];
      for (uint c = r; c < 9u; ++c) acc[e++] += wr * row[c];
    }
  }
  for (uint e = 0u; e < kEntries; ++e) partial[e][lid] = acc[e];
  partial_count[lid] = nonzero;
  barrier();
  for (uint half_size = WG / 2u; half_size > 0u; half_size >>= 1u) {
    if (lid < half_size) {
      for (uint e = 0u; e < kEntries; ++e) partial[e][lid] += partial[e][lid + half_size];
      partial_count[lid] += partial_count[lid + half_size];
    }
    barrier();
  }
  if (lid == 0u) {
    uint e = 0u;
    for (uint r = 0u; r < 9u; ++r) {
      for (uint c = r; c < 9u; ++c) {
        const float v = partial[e++][0];
        gram[82u * b + 9u * r + c] = v;
        gram[82u * b + 9u * c + r] = v;
      }
    }
    gram[82u * b + 81u] = float(partial_count[0]);
  }
}
