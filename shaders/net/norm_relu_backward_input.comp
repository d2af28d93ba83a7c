#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: instance_norm → batch_norm → relu backward: layers/norm_ops.cpp; CPU reference
//   host/reference/instance_norm.cpp, batch_norm.cpp; docs/derivations/instance_norm.md,
//   batch_norm.md.
// Backward of the norm_relu_forward chain, second half: the input gradient (training mode).
// With M = B·L, du = dy · [u > 0] and the channel sums dβ = Σ du, dγ = Σ du·t̂ of
// norm_relu_backward_params:
//   BatchNorm:     dt = γ/√(σ²_bn + ε_bn) · (du − dβ/M − t̂ · dγ/M)
//   InstanceNorm:  dx = (dt − mean_i dt − t · mean_i(dt · t)) / √(σ²_in + ε_in)   (HAS_IN; else dx = dt)
// with the means over the L positions of the row. ACCUMULATE = 1 adds into dx (the input also
// feeds a residual path); otherwise dx is overwritten.
// One workgroup per row (b, g); deterministic tree sums.
// Bindings:
//   0 x        B×G×L
//   1 in_mean  B×G (HAS_IN)
//   2 in_var   B×G
//   3 bn_mean  G
//   4 bn_var   G
//   5 gamma    G
//   6 beta     G
//   7 dy       B×G×L
//   8 d_gamma  G       from norm_relu_backward_params
//   9 d_beta   G
//  10 dx       B×G×L   output
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint HAS_IN = 1;
layout(constant_id = 4) const uint ACCUMULATE = 0;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 1) readonly buffer InMean { float in_mean[]; };
layout(set = 0, binding = 2) readonly buffer InVar { float in_var[]; };
layout(set = 0, binding = 3) readonly buffer BnMean { float bn_mean[]; };
layout(set = 0, binding = 4) readonly buffer BnVar { float bn_var[]; };
layout(set = 0, binding = 5) readonly buffer Gamma { float gamma[]; };
layout(set = 0, binding = 6) readonly buffer Beta { float beta[]; };
layout(set = 0, binding = 7) readonly buffer Dy { float dy[]; };
layout(set = 0, binding = 8) readonly buffer DGamma { float d_gamma[]; };
layout(set = 0, binding = 9) readonly buffer DBeta { float d_beta[]; };
layout(set = 0, binding = 10) buffer Dx { float dx[]; };

layout(push_constant) uniform Push {
  uint batch;     // B
  uint channels;  // G
  uint len;       // L
  float in_eps;
  float bn_eps;
} pc;

#include "net/workgroup_sum.glsl"

float in_rstd(uint row) { return 1.0 / sqrt(in_var[row] + pc.in_eps); }

// t (the BatchNorm input) and dt at position i of row (b, g).
vec2 t_and_dt(uint row, uint g, uint i) {
  const uint idx = row * pc.len + i;
  float t = x[idx];
  if (HAS_IN == 1u) t = (t - in_mean[row]) * in_rstd(row);
  const float inv_m = 1.0 / float(pc.batch * pc.len);
  const float bn_rstd = 1.0 / sqrt(bn_var[g] + pc.bn_eps);
  const float t_hat = (t - bn_mean[g]) * bn_rstd;
  const float du = gamma[g] * t_hat + beta[g] > 0.0 ? dy[idx] : 0.0;
  const float dt = gamma[g] * bn_rstd * (du - d_beta[g] * inv_m - t_hat * (d_gamma[g] * inv_m));
  return vec2(t, dt);
}

void store(uint idx, float v) {
  if (ACCUMULATE == 1u) {
    dx[idx] += v;
  } else {
    dx[idx] = v;
  }
}

void main() {
  const uint row = gl_WorkGroupID.x;  // b·G + g
  const uint g = row % pc.channels;
  const uint lid = gl_LocalInvocationID.x;
  if (HAS_IN == 0u) {
    for (uint i = lid; i < pc.len; i += WG) store(row * pc.len + i, t_and_dt(row, g, i).y);
    return;
  }
  float s_dt = 0.0, s_dt_t = 0.0;
  for (uint i = lid; i < pc.len; i += WG) {
    const vec2 v = t_and_dt(row, g, i);
    s_dt += v.y;
    s_dt_t += v.y * v.x;
  }
  const vec4 total = workgroup_sum(vec4(s_dt, s_dt_t, 0, 0));
  const float inv_l = 1.0 / float(pc.len);
  const float mean_dt = total.x * inv_l;
  const float mean_dt_t = total.y * inv_l;
  const float rstd = in_rstd(row);
  for (uint i = lid; i < pc.len; i += WG) {
    const vec2 v = t_and_dt(row, g, i);
    store(row * pc.len + i, (v.y - mean_dt - v.x * mean_dt_t) * rstd);
  }
}
