#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: instance_norm → batch_norm → relu, fast precision mode: layers/norm_ops.cpp; CPU
//   reference host/reference/instance_norm.cpp; docs/derivations/instance_norm.md.
// The InstanceNorm statistics of the fast mode's chain: the mean and biased variance of each row
// r = b·G + g of x, two passes with compensated sums (net/group_moments.glsl), stored as float
// statistics in the pair layout of channel_stats_forward.comp (hi at [r], lo = 0 at [B·G + r]) for
// norm_affine_forward.comp and the backward kernels. One workgroup per row.
// AFFINE = 1 (an eval forward, whose BatchNorm takes the running statistics): the row's affine map
// of the chain as well, the floats norm_affine_forward.comp would write (net/chain_affine.glsl),
// which then is not dispatched; else bindings 3 to 7 are unused.
// QUADS = 1 (the row pitch a multiple of 4, x 16-byte aligned; the host checks): x is read as
// quads, the last of a row masked to its L elements.
// The _texel twin reads x as a texel buffer (common/read_only_map.glsl).
// Bindings:
//   0 x             B×G×L, rows pc.pitch apart
//   1 in_mean       2×B×G   output
//   2 in_var        2×B×G   output
//   3 running_mean  G       (AFFINE)
//   4 running_var   G
//   5 gamma         G
//   6 beta          G
//   7 affine        2×B×G   output (AFFINE): a[b·G + g], then s at B·G + b·G + g
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint QUADS = 0;
layout(constant_id = 4) const uint AFFINE = 0;
layout(local_size_x_id = 0) in;

#include "common/read_only_map.glsl"

READ_ONLY_MAP(x, 0)
layout(set = 0, binding = 1) writeonly buffer InMean { float in_mean[]; };
layout(set = 0, binding = 2) writeonly buffer InVar { float in_var[]; };
layout(set = 0, binding = 3) readonly buffer RunningMean { float running_mean[]; };
layout(set = 0, binding = 4) readonly buffer RunningVar { float running_var[]; };
layout(set = 0, binding = 5) readonly buffer Gamma { float gamma[]; };
layout(set = 0, binding = 6) readonly buffer Beta { float beta[]; };
layout(set = 0, binding = 7) writeonly buffer Affine { float affine[]; };

layout(push_constant) uniform Push {
  uint rows;      // B·G
  uint len;       // L
  uint pitch;     // elements from one row to the next (≥ L)
  uint channels;  // G
  float in_eps, bn_eps;
} pc;

#include "net/chain_affine.glsl"
#include "net/group_moments.glsl"

void main() {
  const uint r = gl_WorkGroupID.x;
  const vec2 m = moments(r * pc.pitch, 1u, 0u);
  if (gl_LocalInvocationID.x != 0u) return;
  in_mean[r] = m.x;
  in_mean[pc.rows + r] = 0.0;
  in_var[r] = m.y;
  in_var[pc.rows + r] = 0.0;
  if (AFFINE == 0u) return;
  const uint g = r % pc.channels;
  const vec2 as = chain_affine(gamma[g], beta[g], running_mean[g], running_var[g], pc.bn_eps, true,
                               m.x, m.y, pc.in_eps);
  affine[r] = as.x;
  affine[pc.rows + r] = as.y;
}
