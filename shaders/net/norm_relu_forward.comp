#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: instance_norm → batch_norm → relu: layers/norm_ops.cpp; CPU reference
//   host/reference/norm_act_conv.cpp; docs/derivations/instance_norm.md, batch_norm.md.
// The pre-activation chain of OANet's blocks, applied without storing its intermediates:
//   t = HAS_IN ? (x − μ_in[b,g]) / √(σ²_in[b,g] + ε_in) : x        (InstanceNorm, no affine)
//   y = relu(γ_g (t − μ_bn[g]) / √(σ²_bn[g] + ε_bn) + β_g)         (BatchNorm, affine)
// μ_bn, σ²_bn are the batch statistics (training) or the running statistics (eval).
// Both steps in float pairs from pair statistics (channel_stats_forward.comp: why), each result
// rounded once, as the CPU reference rounds t and y: t is the float the BatchNorm statistics were
// taken over.
// One invocation per element; consecutive invocations read consecutive addresses.
// Bindings:
//   0 x        B×G×L
//   1 in_mean  2×B×G hi then lo (read when HAS_IN)
//   2 in_var   2×B×G
//   3 bn_mean  2×G hi then lo (BN_PAIRS: batch statistics), or G (running statistics)
//   4 bn_var   2×G or G
//   5 gamma    G
//   6 beta     G
//   7 y        B×G×L   output
layout(constant_id = 0) const uint WG = 256;
layout(constant_id = 3) const uint HAS_IN = 1;
layout(constant_id = 4) const uint BN_PAIRS = 0;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 1) readonly buffer InMean { float in_mean[]; };
layout(set = 0, binding = 2) readonly buffer InVar { float in_var[]; };
layout(set = 0, binding = 3) readonly buffer BnMean { float bn_mean[]; };
layout(set = 0, binding = 4) readonly buffer BnVar { float bn_var[]; };
layout(set = 0, binding = 5) readonly buffer Gamma { float gamma[]; };
layout(set = 0, binding = 6) readonly buffer Beta { float beta[]; };
layout(set = 0, binding = 7) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint batch;     // B
  uint channels;  // G
  uint len;       // L
  float in_eps, in_eps_lo;  // the ε as float pairs (1e-3 and 1e-5 are not floats)
  float bn_eps, bn_eps_lo;
} pc;

#include "net/float_pair.glsl"

void main() {
  const uint idx = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  if (idx >= pc.batch * pc.channels * pc.len) return;
  const uint row = idx / pc.len;  // b·G + g
  const uint g = row % pc.channels;
  const uint rows = pc.batch * pc.channels;
  float t = x[idx];
  if (HAS_IN == 1u) {
    t = pair_normalized(t, vec2(in_mean[row], in_mean[rows + row]),
                        vec2(in_var[row], in_var[rows + row]), vec2(pc.in_eps, pc.in_eps_lo));
  }
  const vec2 mean = vec2(bn_mean[g], BN_PAIRS == 1u ? bn_mean[pc.channels + g] : 0.0);
  const vec2 var = vec2(bn_var[g], BN_PAIRS == 1u ? bn_var[pc.channels + g] : 0.0);
  const vec2 t_hat = pair_mul(pair_add(vec2(t, 0.0), vec2(-mean.x, -mean.y)),
                              pair_rsqrt(pair_add(var, vec2(pc.bn_eps, pc.bn_eps_lo))));
  const vec2 v = pair_add(pair_mul(vec2(gamma[g], 0.0), t_hat), vec2(beta[g], 0.0));
  precise float rounded = v.x + v.y;
  y[idx] = max(rounded, 0.0);
}
