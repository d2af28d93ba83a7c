#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: DiffUnpool (diff_unpool): layers/diff_unpool_layer.cpp; CPU reference
//   host/reference/diff_unpool.cpp; docs/derivations/diff_unpool.md.
// DiffUnpool's softmax over the clusters (PyTorch dim 1): for each sample b and point n,
//   s[b, k, n] = e[b, k, n] / Σ_k e[b, k, n],   e[b, k, n] = exp(z[b, k, n] − max_k z[b, ·, n])
// One invocation per column (b, n), looping over k in order (deterministic); neighbouring
// invocations read neighbouring addresses, so every step of the loop is a coalesced load.
// As in diff_pool_softmax_forward.comp (and why), e is also returned as hi (in z) + lo (e_lo), with
// the compensated normalizer Σ_k e as a float pair, for the unpooling product to divide once; each
// e is computed once, stored by the summing loop and read back by the last. z is bound twice, read
// at binding 0 (a texel buffer in the _texel twin) and written with e's high half at binding 4:
// each column is read and written by its invocation only, every element read before it is written.
// STORE_S = 0 (an eval forward, whose backward never runs): s is not computed, and binding 1 is
// unused.
// QUADS = 1: one invocation per quad of columns, each column summed as above (N a multiple of 4,
// every map 16-byte aligned; the host checks): a quarter of the load and store loops on CPU
// devices.
// Bindings:
//   0 z     B×K×N, read
//   1 s     B×K×N   output
//   2 norm  B×N×2   output, Σ_k e[b, k, n] as hi, lo
//   3 e_lo  B×K×N   output, lo of e
//   4 e_hi  the range of z: hi of e on return
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint QUADS = 0;
layout(constant_id = 4) const uint STORE_S = 1;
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
  uint batch;     // B
  uint clusters;  // K
  uint points;    // N
} pc;

void column(uint col) {
  const uint b = col / pc.points;
  const uint base = b * pc.clusters * pc.points + (col - b * pc.points);
  float m = -3.402823466e38;
  for (uint k = 0u; k < pc.clusters; ++k) m = max(m, ELEMENT(z, base + k * pc.points));
  vec2 sum = vec2(0.0);  // compensated (sum, accumulated error) of the pairs
  for (uint k = 0u; k < pc.clusters; ++k) {
    const vec2 e = exp_of_difference(ELEMENT(z, base + k * pc.points), m);
    sum = dot2_add(sum, e);
    e_hi[base + k * pc.points] = e.x;
    e_lo[base + k * pc.points] = e.y;
  }
  const vec2 full = fast_two_sum(sum.x, sum.y);
  const float inv = 1.0 / full.x;
  for (uint k = 0u; STORE_S == 1u && k < pc.clusters; ++k) {
    s[base + k * pc.points] = e_hi[base + k * pc.points] * inv;
  }
  norm[2u * col] = full.x;
  norm[2u * col + 1u] = full.y;
}

// Columns col .. col + 3 (col a multiple of 4), each exactly as column() sums it.
void column_quad(uint col) {
  const uint b = col / pc.points;
  const uint base = (b * pc.clusters * pc.points + (col - b * pc.points)) / 4u;
  const uint step = pc.points / 4u;  // quads between clusters
  vec4 m = vec4(-3.402823466e38);
  for (uint k = 0u; k < pc.clusters; ++k) m = max(m, QUAD(z, base + k * step));
  vec2 sum[4] = vec2[4](vec2(0.0), vec2(0.0), vec2(0.0), vec2(0.0));
  for (uint k = 0u; k < pc.clusters; ++k) {
    const vec4 v = QUAD(z, base + k * step);
    vec4 hi, lo;
    for (uint q = 0u; q < 4u; ++q) {
      const vec2 e = exp_of_difference(v[q], m[q]);
      sum[q] = dot2_add(sum[q], e);
      hi[q] = e.x;
      lo[q] = e.y;
    }
    e_hi4[base + k * step] = hi;
    e_lo4[base + k * step] = lo;
  }
  vec4 inv;
  for (uint q = 0u; q < 4u; ++q) {
    const vec2 full = fast_two_sum(sum[q].x, sum[q].y);
    inv[q] = 1.0 / full.x;
    norm[2u * (col + q)] = full.x;
    norm[2u * (col + q) + 1u] = full.y;
  }
  for (uint k = 0u; STORE_S == 1u && k < pc.clusters; ++k) {
    s4[base + k * step] = e_hi4[base + k * step] * inv;
  }
}

void main() {
  const uint col = gl_GlobalInvocationID.x * (QUADS == 1u ? 4u : 1u);
  if (col >= pc.batch * pc.points) return;
  if (QUADS == 1u) {
    column_quad(col);
  } else {
    column(col);
  }
}
