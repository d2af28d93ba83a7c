#version 450
#extension GL_GOOGLE_include_directive : require
// Mean and biased variance of each normalization group of a feature map, two-pass
// (mean first, then Σ(v − mean)², no E[x²] − mean² cancellation), deterministic tree sums.
//   PER_SAMPLE = 1 (InstanceNorm):  group r = (b, g), over the L positions of row r.
//   PER_SAMPLE = 0 (BatchNorm):     group g, over all B × L positions of channel g; with
//     PRE_NORM = 1 the values are first instance-normalized, v = (x − μ_in[b,g]) / √(σ²_in[b,g] + ε_in)
//     (the IN → BN chain, without storing the IN output), and with UPDATE_RUNNING = 1 the running
//     statistics are updated as PyTorch does: r_μ ← (1 − m) r_μ + m μ, r_σ² ← (1 − m) r_σ² + m σ² M/(M − 1),
//     M = B·L.
// One workgroup per group.
// Bindings:
//   0 x            B×G×L   input feature map
//   1 pre_mean     B×G     InstanceNorm statistics (read when PRE_NORM)
//   2 pre_var      B×G
//   3 mean         B×G (PER_SAMPLE) or G     output
//   4 var          B×G (PER_SAMPLE) or G     output, biased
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
  uint batch;      // B
  uint channels;   // G
  uint len;        // L
  float pre_eps;   // ε of the InstanceNorm applied first (PRE_NORM)
  float momentum;  // running-statistics momentum (UPDATE_RUNNING)
} pc;

#include "net/workgroup_sum.glsl"

// Element j of group |g|: j in [0, count()).
float value(uint g, uint j) {
  if (PER_SAMPLE == 1u) return x[g * pc.len + j];
  const uint b = j / pc.len;
  const uint i = j - b * pc.len;
  const uint row = b * pc.channels + g;
  float v = x[row * pc.len + i];
  if (PRE_NORM == 1u) v = (v - pre_mean[row]) / sqrt(pre_var[row] + pc.pre_eps);
  return v;
}

uint count() { return PER_SAMPLE == 1u ? pc.len : pc.batch * pc.len; }

void main() {
  const uint g = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  const uint m = count();

  float s = 0.0;
  for (uint j = lid; j < m; j += WG) s += value(g, j);
  const float mu = workgroup_sum(vec4(s, 0, 0, 0)).x / float(m);

  float q = 0.0;
  for (uint j = lid; j < m; j += WG) {
    const float d = value(g, j) - mu;
    q += d * d;
  }
  const float var = workgroup_sum(vec4(q, 0, 0, 0)).x / float(m);

  if (lid == 0u) {
    mean_out[g] = mu;
    var_out[g] = var;
    if (UPDATE_RUNNING == 1u) {
      const float unbiased = m > 1u ? var * float(m) / float(m - 1u) : var;
      running_mean[g] = (1.0 - pc.momentum) * running_mean[g] + pc.momentum * mu;
      running_var[g] = (1.0 - pc.momentum) * running_var[g] + pc.momentum * unbiased;
    }
  }
}
