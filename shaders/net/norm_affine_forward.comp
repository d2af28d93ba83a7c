#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: instance_norm → batch_norm → relu, fast precision mode: layers/norm_ops.cpp; CPU
//   reference host/reference/instance_norm.cpp, batch_norm.cpp; docs/derivations/instance_norm.md,
//   batch_norm.md.
// The chain y = relu(γ (t − μ_bn) / √(σ²_bn + ε_bn) + β), t = HAS_IN ? (x − μ_b) / √(σ²_b + ε_in) : x,
// is an affine map of x per (sample b, channel g) followed by a ReLU: y = relu(a[b,g]·x + s[b,g]).
// This kernel writes a and s, which the next convolution applies as it loads its operand
// (matmul_bias_affine_relu), so t and y are never stored.
// The statistics in two passes over each group (the mean, then the centered squares, compensated
// sums; net/group_moments.glsl): one-pass alternatives (shifted sums, Welford with Chan's merge)
// cost the tiny parity fixture's second-stage gradients up to 1.4× its rule (docs/numerics.md).
// HAS_IN: the InstanceNorm statistics of every (b, g) row, computed here (IN_FROM_ROWS = 0: in a
// loop over b, the batch of 1 where one workgroup per channel is one per row) or read from
// instance_norm_moments_forward.comp (IN_FROM_ROWS = 1), which spreads a larger batch over B·G
// workgroups dispatched before this kernel instead of that loop. Both compute the same floats.
// In an eval forward with IN_FROM_ROWS that kernel writes the affine map too (net/chain_affine.glsl,
// the same floats), and this one is not dispatched.
// With the InstanceNorm first, the BatchNorm statistics of t follow from the per-sample ones:
// every row of t has mean 0 and variance σ²_b/(σ²_b + ε_in), so μ_bn = 0 and
// σ²_bn = mean_b σ²_b/(σ²_b + ε_in), exactly what the batch statistics of t are in exact arithmetic.
// TRAINING: the batch statistics, stored hi (the lo halves 0) as channel_stats_forward.comp stores
// them for the backward kernels, and the running statistics updated as PyTorch does
// (r ← (1 − m) r + m v, the variance unbiased by M/(M − 1), M = B·L). Otherwise the running
// statistics are used.
// RANK_SYNC (with TRAINING, data-parallel training): only the statistics of this rank's shard are
// written; a host step makes them the global batch's, and batch_norm_rank_finish.comp updates the
// running statistics and writes the affine map from those.
// One workgroup per channel g. QUADS = 1 (the row pitch a multiple of 4, x 16-byte aligned; the
// host checks): x is read as quads, the last of a row masked to its L elements.
// The _texel twin reads x as a texel buffer (common/read_only_map.glsl).
// Bindings:
//   0 x            B×G×L, rows pc.pitch apart
//   1 in_mean      2×B×G   when HAS_IN: the InstanceNorm statistics, hi then lo = 0: output, or
//   2 in_var       2×B×G   read with IN_FROM_ROWS
//   3 bn_mean      2×G     output when TRAINING
//   4 bn_var       2×G     output when TRAINING, biased
//   5 running_mean G       read, updated when TRAINING
//   6 running_var  G
//   7 gamma        G
//   8 beta         G
//   9 affine       2×B×G   output: a[b·G + g], then s at B·G + b·G + g
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint HAS_IN = 1;
layout(constant_id = 4) const uint TRAINING = 0;
layout(constant_id = 5) const uint RANK_SYNC = 0;
layout(constant_id = 6) const uint QUADS = 0;
layout(constant_id = 7) const uint IN_FROM_ROWS = 0;
layout(local_size_x_id = 0) in;

#include "common/read_only_map.glsl"

READ_ONLY_MAP(x, 0)
layout(set = 0, binding = 1) buffer InMean { float in_mean[]; };  // read back by its writer
layout(set = 0, binding = 2) buffer InVar { float in_var[]; };
layout(set = 0, binding = 3) writeonly buffer BnMean { float bn_mean[]; };
layout(set = 0, binding = 4) writeonly buffer BnVar { float bn_var[]; };
layout(set = 0, binding = 5) buffer RunningMean { float running_mean[]; };
layout(set = 0, binding = 6) buffer RunningVar { float running_var[]; };
layout(set = 0, binding = 7) readonly buffer Gamma { float gamma[]; };
layout(set = 0, binding = 8) readonly buffer Beta { float beta[]; };
layout(set = 0, binding = 9) writeonly buffer Affine { float affine[]; };

layout(push_constant) uniform Push {
  uint batch;     // B
  uint channels;  // G
  uint len;       // L
  float in_eps, bn_eps, momentum;
  uint pitch;     // elements from one row to the next (≥ L)
} pc;

#include "net/chain_affine.glsl"
#include "net/group_moments.glsl"

void main() {
  const uint g = gl_WorkGroupID.x, G = pc.channels, B = pc.batch;
  const bool leader = gl_LocalInvocationID.x == 0u;
  float mu_bn = running_mean[g], var_bn = running_var[g];
  if (TRAINING == 1u || HAS_IN == 1u) {
    float normalized_var_sum = 0.0;  // Σ_b σ²_b/(σ²_b + ε_in), in sample order
    if (HAS_IN == 1u) {
      for (uint b = 0u; b < B; ++b) {
        float v;
        if (IN_FROM_ROWS == 1u) {
          v = in_var[b * G + g];
        } else {
          const vec2 m = moments((b * G + g) * pc.pitch, 1u, 0u);
          v = m.y;
          if (leader) {
            in_mean[b * G + g] = m.x;
            in_mean[B * G + b * G + g] = 0.0;
            in_var[b * G + g] = m.y;
            in_var[B * G + b * G + g] = 0.0;
          }
        }
        normalized_var_sum += v / (v + pc.in_eps);
      }
    }
    if (TRAINING == 1u) {
      const vec2 m = HAS_IN == 1u ? vec2(0.0, normalized_var_sum / float(B))
                                  : moments(g * pc.pitch, B, G * pc.pitch);
      mu_bn = m.x;
      var_bn = m.y;
      if (leader) {
        bn_mean[g] = m.x;
        bn_mean[G + g] = 0.0;
        bn_var[g] = m.y;
        bn_var[G + g] = 0.0;
      }
      if (RANK_SYNC == 1u) return;
      if (leader) {
        const float count = float(B * pc.len);
        const float unbiased = count > 1.0 ? m.y * count / (count - 1.0) : m.y;
        running_mean[g] = (1.0 - pc.momentum) * running_mean[g] + pc.momentum * m.x;
        running_var[g] = (1.0 - pc.momentum) * running_var[g] + pc.momentum * unbiased;
      }
    }
  }
  if (!leader) return;
  for (uint b = 0u; b < B; ++b) {
    const uint r = b * G + g;
    const vec2 as = chain_affine(gamma[g], beta[g], mu_bn, var_bn, pc.bn_eps, HAS_IN == 1u,
                                 HAS_IN == 1u ? in_mean[r] : 0.0, HAS_IN == 1u ? in_var[r] : 0.0,
                                 pc.in_eps);
    affine[r] = as.x;
    affine[B * G + r] = as.y;
  }
}
