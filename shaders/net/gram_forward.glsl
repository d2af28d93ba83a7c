// The weighted eight-point Gram matrix of every sample, the only thing the host eigensolver needs
// (included by gram_forward.comp and gram_forward_f64.comp, which differ only in ACC_T):
//   X_i = [x2·x1, x2·y1, x2, y2·x1, y2·y1, y2, x1, y1, 1]    (row-major expansion of x2ᵀ E x1)
//   XwX[b] = Σ_i w_i X_iᵀ X_i   (9×9, symmetric),   nonzero[b] = #{i : w_i > 0}
// The 45 upper-triangle entries are accumulated per invocation in ACC_T (double when the device
// has shaderFloat64: the -DGRAM_DOUBLE variant gram_forward_f64; else float) over a strided
// share of the points, then added by a fixed binary tree in shared memory (deterministic).
// One workgroup per sample; WG × (45 · sizeof(ACC_T) + 4) bytes of shared memory (WG = 64 in
// double: 23 KiB); the host picks WG so that this fits the device's limit.
// Bindings:
//   0 xs    B×N×4
//   1 w     B×N
//   2 gram  B×82 ACC_T: the 81 entries of XwX row-major, then the non-zero count   output
#ifdef GRAM_DOUBLE
#extension GL_ARB_gpu_shader_fp64 : require
#define ACC_T double
#else
#define ACC_T float
#endif
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Xs { float xs[]; };
layout(set = 0, binding = 1) readonly buffer W { float w[]; };
layout(set = 0, binding = 2) writeonly buffer Gram { ACC_T gram[]; };

layout(push_constant) uniform Push {
  uint points;  // N
} pc;

const uint kEntries = 45u;  // upper triangle of 9×9, row by row
shared ACC_T partial[kEntries][WG];
shared uint partial_count[WG];

void main() {
  const uint b = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  ACC_T acc[kEntries];
  for (uint e = 0u; e < kEntries; ++e) acc[e] = ACC_T(0);
  uint nonzero = 0u;
  for (uint n = lid; n < pc.points; n += WG) {
    const uint p = b * pc.points + n;
    const ACC_T wi = ACC_T(w[p]);
    if (w[p] > 0.0) ++nonzero;
    const ACC_T x1 = ACC_T(xs[4u * p]), y1 = ACC_T(xs[4u * p + 1u]);
    const ACC_T x2 = ACC_T(xs[4u * p + 2u]), y2 = ACC_T(xs[4u * p + 3u]);
    const ACC_T row[9] = ACC_T[9](x2 * x1, x2 * y1, x2, y2 * x1, y2 * y1, y2, x1, y1, ACC_T(1));
    uint e = 0u;
    for (uint r = 0u; r < 9u; ++r) {
      const ACC_T wr = wi * row[r];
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
        const ACC_T v = partial[e++][0];
        gram[82u * b + 9u * r + c] = v;
        gram[82u * b + 9u * c + r] = v;
      }
    }
    gram[82u * b + 81u] = ACC_T(partial_count[0]);
  }
}
