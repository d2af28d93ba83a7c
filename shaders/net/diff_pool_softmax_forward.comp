#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: DiffPool (diff_pool): layers/diff_pool_layer.cpp; CPU reference
//   host/reference/diff_pool.cpp; docs/derivations/diff_pool.md.
// DiffPool's softmax over the points (PyTorch dim 2): for each row r = (b, k) of length L,
//   s[r, i] = e[r, i] / Σ_i e[r, i],   e[r, i] = exp(z[r, i] − max_i z[r, ·])
// One workgroup per row; deterministic tree max and sum.
// For the pooling product (matmul_compensated_pair), which takes the unnormalized e and divides
// once, e is also returned as a float pair, z ← hi and e_lo ← lo (exp_of_difference: e to about
// 2⁻²⁹), with the normalizer Σ e as a float pair too (compensated): rounding s = e/Σe, or e itself,
// before multiplying costs the accuracy later stages need (docs/numerics.md). s is what the
// backward uses. Each e is computed once: the summing pass stores it, and the last pass reads it
// back (each invocation its own elements, so no barrier).
// z is bound twice: read-only at binding 0 (a texel buffer in the _texel twin), and as e_hi at
// binding 4, where e's high half is written over it. Every element is read through binding 0 only
// before it is written, and only by the invocation that writes it (the max pass ends at the
// workgroup's barrier), so the two views never disagree about a value that is read.
// STORE_S = 0 (an eval forward, whose backward never runs): s is not computed, and binding 1 is
// unused. STORE_LO = 0 (the fast mode, whose product takes e's float hi alone): e_lo is not
// written, and binding 3 is unused; the normalizer is still the compensated sum of the pairs.
// QUADS = 1: every invocation takes quads (the row pitch a multiple of 4, every map 16-byte
// aligned; the host checks), a quarter of the load and store loops on CPU devices.
// Bindings:
//   0 z     R×L (R = B·K rows, pc.pitch apart), read
//   1 s     like z  output
//   2 norm  R×2     output, Σ_i e[r, i] as hi, lo
//   3 e_lo  like z  output, lo of e (STORE_LO)
//   4 e_hi  the range of z: hi of e on return
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint QUADS = 0;
layout(constant_id = 4) const uint STORE_S = 1;
layout(constant_id = 5) const uint STORE_LO = 1;
layout(local_size_x_id = 0) in;

#include "common/read_only_map.glsl"

READ_ONLY_MAP(z, 0)
layout(set = 0, binding = 4) buffer EHigh { float e_hi[]; };
layout(set = 0, binding = 4) buffer EHigh4 { vec4 e_hi4[]; };
layout(set = 0, binding = 1) writeonly buffer S { float s[]; };
layout(set = 0, binding = 1) writeonly buffer S4 { vec4 s4[]; };
layout(set = 0, binding = 2) writeonly buffer Norm { float norm[]; };
layout(set = 0, binding = 3) writeonly buffer ELow { float e_lo[]; };
layout(set = 0, binding = 3) writeonly buffer ELow4 { vec4 e_lo4[]; };

#include "net/activations.glsl"

layout(push_constant) uniform Push {
  uint len;     // L
  uint pitch;   // elements from one row to the next (≥ L)
} pc;

#include "net/workgroup_sum.glsl"

void main() {
  const uint lid = gl_LocalInvocationID.x;
  // In elements or quads; the last quad of a row is masked to its L elements (the padding up to
  // the pitch is neither read into a value nor summed; e and s get 0 there).
  const uint len = QUADS == 1u ? (pc.len + 3u) / 4u : pc.len;
  const uint base = gl_WorkGroupID.x * (QUADS == 1u ? pc.pitch / 4u : pc.pitch);
  float m = -3.402823466e38;
  for (uint i = lid; i < len; i += WG) {
    if (QUADS == 1u) {
      const vec4 v = QUAD(z, base + i);
      for (uint q = 0u; q < 4u; ++q)
        if (4u * i + q < pc.len) m = max(m, v[q]);
    } else {
      m = max(m, ELEMENT(z, base + i));
    }
  }
  m = workgroup_max(m);
  // Compensated partial sums (sum, accumulated error) of the pairs; both go through the
  // error-free tree.
  vec2 sum = vec2(0.0);
  for (uint i = lid; i < len; i += WG) {
    if (QUADS == 1u) {
      const vec4 v = QUAD(z, base + i);
      vec4 hi = vec4(0.0), lo = vec4(0.0);
      for (uint q = 0u; q < 4u; ++q) {
        if (4u * i + q >= pc.len) continue;
        const vec2 e = exp_of_difference(v[q], m);
        sum = dot2_add(sum, e);
        hi[q] = e.x;
        lo[q] = e.y;
      }
      e_hi4[base + i] = hi;
      if (STORE_LO == 1u) e_lo4[base + i] = lo;
    } else {
      const vec2 e = exp_of_difference(ELEMENT(z, base + i), m);
      sum = dot2_add(sum, e);
      e_hi[base + i] = e.x;
      if (STORE_LO == 1u) e_lo[base + i] = e.y;
    }
  }
  const vec2 total = workgroup_sum_pair(sum);
  const vec2 full = fast_two_sum(total.x, total.y);
  const float inv = 1.0 / full.x;
  for (uint i = lid; STORE_S == 1u && i < len; i += WG) {
    if (QUADS == 1u) {
      s4[base + i] = e_hi4[base + i] * inv;
    } else {
      s[base + i] = e_hi[base + i] * inv;
    }
  }
  if (lid == 0u) {
    norm[2u * gl_WorkGroupID.x] = full.x;
    norm[2u * gl_WorkGroupID.x + 1u] = full.y;
  }
}
