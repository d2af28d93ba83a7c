#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: instance_norm → batch_norm → relu backward: layers/norm_ops.cpp; CPU reference
//   host/reference/batch_norm.cpp; docs/derivations/batch_norm.md.
// Backward of the norm_relu_forward chain, first half: the BatchNorm parameter gradients, which
// are also the two channel sums the input gradient needs (training mode, batch statistics):
//   t̂ = (t − μ_bn) / √(σ²_bn + ε_bn), u = γ t̂ + β, du = dy · [u > 0]
//   dβ_g = Σ_{b,i} du,   dγ_g = Σ_{b,i} du · t̂          (t recomputed from x as in the forward)
// One workgroup per channel g; deterministic tree sums. QUADS = 1 (L a multiple of 4, the maps
// 16-byte aligned; the host checks): x and dy are read as quads.
// The _texel twin reads x and dy as texel buffers (common/read_only_map.glsl).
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
layout(constant_id = 4) const uint QUADS = 0;
layout(local_size_x_id = 0) in;

#include "common/read_only_map.glsl"

READ_ONLY_MAP(x, 0)
layout(set = 0, binding = 1) readonly buffer InMean { float in_mean[]; };
layout(set = 0, binding = 2) readonly buffer InVar { float in_var[]; };
layout(set = 0, binding = 3) readonly buffer BnMean { float bn_mean[]; };
layout(set = 0, binding = 4) readonly buffer BnVar { float bn_var[]; };
layout(set = 0, binding = 5) readonly buffer Gamma { float gamma[]; };
layout(set = 0, binding = 6) readonly buffer Beta { float beta[]; };
READ_ONLY_MAP(dy, 7)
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

// The constants of channel g, and of its row in one sample.
struct Constants {
  float mean, sd;  // the IN's, HAS_IN
  float mu, bn_rstd, gamma, beta;
};

// (du, du·t̂) of an element x with output gradient g.
vec2 terms(Constants k, float xv, float g) {
  float t = xv;
  if (HAS_IN == 1u) t = (t - k.mean) / k.sd;
  const float t_hat = (t - k.mu) * k.bn_rstd;
  const float du = k.gamma * t_hat + k.beta > 0.0 ? g : 0.0;
  return vec2(du, du * t_hat);
}

void main() {
  const uint g = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  // Every per-channel and per-row value is loaded outside the element loops: inside a loop every
  // storage-buffer load is a loop over the lanes on CPU devices.
  Constants k;
  k.bn_rstd = 1.0 / sqrt(bn_var[g] + pc.bn_eps);
  k.mu = bn_mean[g];
  k.gamma = gamma[g];
  k.beta = beta[g];
  vec2 sums = vec2(0.0);  // Σ du, Σ du·t̂
  for (uint b = 0; b < pc.batch; ++b) {
    const uint row = b * pc.channels + g;
    k.mean = HAS_IN == 1u ? in_mean[row] : 0.0;
    k.sd = HAS_IN == 1u ? sqrt(in_var[row] + pc.in_eps) : 1.0;
    const uint first = row * pc.len, end = first + pc.len;
    if (QUADS == 1u) {
      for (uint q = first / 4u + lid; q < end / 4u; q += WG) {
        const vec4 xq = QUAD(x, q), gq = QUAD(dy, q);
        for (uint e = 0u; e < 4u; ++e) sums += terms(k, xq[e], gq[e]);
      }
    } else {
      for (uint idx = first + lid; idx < end; idx += WG)
        sums += terms(k, ELEMENT(x, idx), ELEMENT(dy, idx));
    }
  }
  const vec4 total = workgroup_sum(vec4(sums, 0, 0));
  if (lid == 0u) {
    d_beta[g] = total.x;
    d_gamma[g] = total.y;
  }
}
