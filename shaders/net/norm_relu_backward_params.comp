#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: instance_norm → batch_norm → relu backward: layers/norm_ops.cpp; CPU reference
//   host/reference/batch_norm.cpp; docs/derivations/batch_norm.md.
// Backward of the norm_relu_forward chain, first half: the BatchNorm parameter gradients, which
// are also the two channel sums the input gradient needs (training mode, batch statistics):
//   t̂ = (t − μ_bn) / √(σ²_bn + ε_bn), u = γ t̂ + β, du = dy · [u > 0]
//   dβ_g = Σ_{b,i} du,   dγ_g = Σ_{b,i} du · t̂          (t recomputed from x as in the forward)
// One workgroup per channel g; deterministic tree sums.
// Bindings:
//   0 x        B×G×L   the chain's input
//   1 in_mean  B×G (HAS_IN)
//   2 in_var   B×G
//   3 bn_mean  G       batch statistics of t
//   4 bn_var   G
//   5 gamma    G
//   6 beta     G
//   7 dy       B×G×L   gradient of the chain's output
//   8 d_gamma  G       output (overwritten)
//   9 d_beta   G       output (overwritten)
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint HAS_IN = 1;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 1) readonly buffer InMean { float in_mean[]; };
layout(set = 0, binding = 2) readonly buffer InVar { float in_var[]; };
layout(set = 0, binding = 3) readonly buffer BnMean { float bn_mean[]; };
layout(set = 0, binding = 4) readonly buffer BnVar { float bn_var[]; };
layout(set = 0, binding = 5) readonly buffer Gamma { float gamma[]; };
layout(set = 0, binding = 6) readonly buffer Beta { float beta[]; };
layout(set = 0, binding = 7) readonly buffer Dy { float dy[]; };
layout(set = 0, binding = 8) writeonly buffer DGamma { float d_gamma[]; };
layout(set = 0, binding = 9) writeonly buffer DBeta { float d_beta[]; };

layout(push_constant) uniform Push {
  uint batch;     // B
  uint channels;  // G
  uint len;       // L
  float in_eps;
  float bn_eps;
} pc;

#include "net/workgroup_sum.glsl"

void main() {
  const uint g = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  const uint m = pc.batch * pc.len;
  const float bn_rstd = 1.0 / sqrt(bn_var[g] + pc.bn_eps);
  float s_du = 0.0, s_du_t = 0.0;
  for (uint j = lid; j < m; j += WG) {
    const uint b = j / pc.len;
    const uint row = b * pc.channels + g;
    const uint idx = row * pc.len + (j - b * pc.len);
    float t = x[idx];
    if (HAS_IN == 1u) t = (t - in_mean[row]) / sqrt(in_var[row] + pc.in_eps);
    const float t_hat = (t - bn_mean[g]) * bn_rstd;
    const float du = gamma[g] * t_hat + beta[g] > 0.0 ? dy[idx] : 0.0;
    s_du += du;
    s_du_t += du * t_hat;
  }
  const vec4 total = workgroup_sum(vec4(s_du, s_du_t, 0, 0));
  if (lid == 0u) {
    d_beta[g] = total.x;
    d_gamma[g] = total.y;
  }
}
