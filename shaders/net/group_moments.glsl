// The fast mode's statistics of one normalization group of a B×G×L map x (READ_ONLY_MAP(x, ·),
// push constant pc.len = L, spec constants WG and QUADS: rows start on quads; the callers place
// them pc.pitch elements apart): included by norm_affine_forward.comp
// (the BatchNorm groups) and instance_norm_moments_forward.comp (the InstanceNorm groups), so that
// both compute them with the same sums in the same order. Every invocation of the workgroup must
// call moments() (it contains barriers).
#ifndef OANET_GROUP_MOMENTS_GLSL
#define OANET_GROUP_MOMENTS_GLSL

#include "net/workgroup_sum.glsl"

// Σ (x − center)^power (power 1 or 2) over the group of moments() as a float pair: each
// invocation's compensated partial, then the error-free tree.
vec2 group_sum(uint row0, uint rows, uint stride, float center, uint power) {
  const uint lid = gl_LocalInvocationID.x;
  vec2 partial = vec2(0.0);
  for (uint j = 0u; j < rows; ++j) {
    const uint first = row0 + j * stride;
    if (QUADS == 1u) {
      // The row's quads, the last one masked to the row's L elements where the rows are padded
      // (L not a multiple of 4): the padding is never summed.
      const uint end = first + pc.len;
      for (uint q = first / 4u + lid; 4u * q < end; q += WG) {
        const vec4 d = QUAD(x, q) - center;
        for (uint e = 0u; e < 4u; ++e)
          if (4u * q + e < end)
            partial = dot2_add(partial, vec2(power == 2u ? d[e] * d[e] : d[e], 0.0));
      }
    } else {
      for (uint i = lid; i < pc.len; i += WG) {
        const float d = ELEMENT(x, first + i) - center;
        partial = dot2_add(partial, vec2(power == 2u ? d * d : d, 0.0));
      }
    }
  }
  return workgroup_sum_pair(partial);
}

// Mean and biased variance of x[row0 + j·stride + i], j < rows, i < L (rows = 1: one sample's row;
// rows = B: channel g over the batch; row0 and stride multiples of 4 with QUADS), two passes (the mean, then Σ(x − mean)²), each sum
// compensated (a float pair per invocation, through the error-free tree): plain float sums made
// the statistics depend on how the elements are split among the invocations, and a split into
// quads quadrupled the tiny parity fixture's second-stage gradient error (docs/numerics.md). The
// group is small enough to be read twice from cache; on lavapipe neither that read nor the extra
// flops set the kernels' time (docs/performance-history.md, 2026-12-15).
vec2 moments(uint row0, uint rows, uint stride) {
  const float n = float(rows * pc.len);
  const vec2 sum = group_sum(row0, rows, stride, 0.0, 1u);
  const float mean = (sum.x + sum.y) / n;
  const vec2 squares = group_sum(row0, rows, stride, mean, 2u);
  return vec2(mean, (squares.x + squares.y) / n);
}

#endif
