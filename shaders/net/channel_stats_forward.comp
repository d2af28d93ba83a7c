#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: instance_norm and batch_norm statistics: layers/norm_ops.cpp; CPU reference
//   host/reference/instance_norm.cpp, batch_norm.cpp; docs/derivations/instance_norm.md,
//   batch_norm.md.
// Mean and biased variance of each normalization group of a feature map, two-pass
// (mean first, then Σ(v − mean)², no E[x²] − mean² cancellation), as float pairs: compensated
// sums through an error-free tree (deterministic), so the statistics carry about 48 bits, as the
// CPU reference's double statistics do. Rounded to float they would shift or scale every value of
// a group alike, and such correlated errors survive the sums over points that follow (the pooling
// products) where independent roundings average out (docs/numerics.md, "Accuracy").
//   PER_SAMPLE = 1 (InstanceNorm):  group r = (b, g), over the L positions of row r.
//   PER_SAMPLE = 0 (BatchNorm):     group g, over all B × L positions of channel g; with
//     PRE_NORM = 1 the values are first instance-normalized, v = (x − μ_in[b,g]) / √(σ²_in[b,g] + ε_in)
//     rounded to float as norm_relu_forward rounds them (the IN → BN chain, without storing the IN
//     output), and with UPDATE_RUNNING = 1 the running statistics are updated as PyTorch does:
//     r_μ ← (1 − m) r_μ + m μ, r_σ² ← (1 − m) r_σ² + m σ² M/(M − 1), M = B·L (from the hi parts).
// One workgroup per group; the pair of group g is stored as hi at [g], lo at [groups + g], so the
// backward kernels read the hi parts as plain float statistics.
// Bindings:
//   0 x            B×G×L   input feature map, rows pc.pitch apart
//   1 pre_mean     2×B×G   InstanceNorm statistics, hi then lo (read when PRE_NORM)
//   2 pre_var      2×B×G
//   3 mean         2×B×G (PER_SAMPLE) or 2×G     output, hi then lo
//   4 var          2×B×G (PER_SAMPLE) or 2×G     output, biased, hi then lo
//   5 running_mean G       read-write when UPDATE_RUNNING
//   6 running_var  G
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint PER_SAMPLE = 1;
layout(constant_id = 4) const uint PRE_NORM = 0;
layout(constant_id = 5) const uint UPDATE_RUNNING = 0;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 1) readonly buffer PreMean { float pre_mean[]; };
layout(set = 0, binding = 2) readonly buffer PreVar { float pre_var[]; };
layout(set = 0, binding = 3) writeonly buffer Mean { float mean_out[]; };
layout(set = 0, binding = 4) writeonly buffer Var { float var_out[]; };
layout(set = 0, binding = 5) buffer RunningMean { float running_mean[]; };
layout(set = 0, binding = 6) buffer RunningVar { float running_var[]; };

layout(push_constant) uniform Push {
  uint batch;       // B
  uint channels;    // G
  uint len;         // L
  float pre_eps;    // ε of the InstanceNorm applied first (PRE_NORM), as a pair
  float pre_eps_lo;
  float momentum;   // running-statistics momentum (UPDATE_RUNNING)
  uint pitch;       // elements from one row of x to the next (≥ L)
} pc;

#include "net/float_pair.glsl"
#include "net/workgroup_sum.glsl"

// Element j of group |g|: j in [0, count()).
float value(uint g, uint j) {
  if (PER_SAMPLE == 1u) return x[g * pc.pitch + j];
  const uint b = j / pc.len;
  const uint i = j - b * pc.len;
  const uint row = b * pc.channels + g;
  const float v = x[row * pc.pitch + i];
  if (PRE_NORM == 0u) return v;
  const uint rows = pc.batch * pc.channels;
  return pair_normalized(v, vec2(pre_mean[row], pre_mean[rows + row]),
                         vec2(pre_var[row], pre_var[rows + row]), vec2(pc.pre_eps, pc.pre_eps_lo));
}

uint count() { return PER_SAMPLE == 1u ? pc.len : pc.batch * pc.len; }

void main() {
  const uint g = gl_WorkGroupID.x;
  const uint groups = gl_NumWorkGroups.x;
  const uint lid = gl_LocalInvocationID.x;
  const uint m = count();

  vec2 s = vec2(0.0);
  for (uint j = lid; j < m; j += WG) s = dot2_add(s, vec2(value(g, j), 0.0));
  const vec2 mu = pair_div(workgroup_sum_pair(s), float(m));

  vec2 q = vec2(0.0);
  for (uint j = lid; j < m; j += WG) {
    const vec2 d = pair_add(vec2(value(g, j), 0.0), vec2(-mu.x, -mu.y));
    q = dot2_add(q, pair_mul(d, d));
  }
  const vec2 var = pair_div(workgroup_sum_pair(q), float(m));

  if (lid == 0u) {
    mean_out[g] = mu.x;
    mean_out[groups + g] = mu.y;
    var_out[g] = var.x;
    var_out[groups + g] = var.y;
    if (UPDATE_RUNNING == 1u) {
      const float unbiased = m > 1u ? var.x * float(m) / float(m - 1u) : var.x;
      running_mean[g] = (1.0 - pc.momentum) * running_mean[g] + pc.momentum * mu.x;
      running_var[g] = (1.0 - pc.momentum) * running_var[g] + pc.momentum * unbiased;
    }
  }
}
