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
// feeds a residual path); otherwise dx is overwritten. RESIDUAL = 1 adds a map r shaped like dx
// as well, dx (+)= dx_chain + r: the gradient of a residual block's identity path, summed here
// instead of by a separate pass.
// One workgroup per row (b, g); deterministic tree sums. QUADS = 1 (L a multiple of 4, the maps
// 16-byte aligned; the host checks): x, dy and dx are read and written as quads, a quarter of the
// loads (each a loop over the lanes on CPU devices).
// The _texel twin reads x, dy and r as texel buffers (common/read_only_map.glsl).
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
//  11 r        B×G×L   (RESIDUAL)
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint HAS_IN = 1;
layout(constant_id = 4) const uint ACCUMULATE = 0;
layout(constant_id = 5) const uint QUADS = 0;
layout(constant_id = 6) const uint RESIDUAL = 0;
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
layout(set = 0, binding = 8) readonly buffer DGamma { float d_gamma[]; };
layout(set = 0, binding = 9) readonly buffer DBeta { float d_beta[]; };
layout(set = 0, binding = 10) buffer Dx { float dx[]; };
layout(set = 0, binding = 10) buffer Dx4 { vec4 dx4[]; };
READ_ONLY_MAP(r, 11)

layout(push_constant) uniform Push {
  uint batch;     // B
  uint channels;  // G
  uint len;       // L
  float in_eps;
  float bn_eps;
} pc;

#include "net/workgroup_sum.glsl"

float in_rstd(uint row) { return 1.0 / sqrt(in_var[row] + pc.in_eps); }

// The constants of row (b, g), loaded once: inside a loop every storage-buffer load is a loop over
// the lanes on CPU devices, and the compiler may not hoist one past the stores to dx.
struct RowConstants {
  float in_mean, in_rstd;  // HAS_IN
  float bn_mean, bn_rstd, gamma, beta;
  float scale;                   // γ/√(σ²_bn + ε_bn)
  float d_beta_m, d_gamma_m;     // dβ/M, dγ/M
};

RowConstants row_constants(uint row, uint g) {
  RowConstants r;
  r.in_mean = HAS_IN == 1u ? in_mean[row] : 0.0;
  r.in_rstd = HAS_IN == 1u ? in_rstd(row) : 1.0;
  const float inv_m = 1.0 / float(pc.batch * pc.len);
  r.bn_mean = bn_mean[g];
  r.bn_rstd = 1.0 / sqrt(bn_var[g] + pc.bn_eps);
  r.gamma = gamma[g];
  r.beta = beta[g];
  r.scale = r.gamma * r.bn_rstd;
  r.d_beta_m = d_beta[g] * inv_m;
  r.d_gamma_m = d_gamma[g] * inv_m;
  return r;
}

// t (the BatchNorm input) and dt of an element x of the row with output gradient g.
vec2 t_and_dt(RowConstants r, float xv, float g) {
  float t = xv;
  if (HAS_IN == 1u) t = (t - r.in_mean) * r.in_rstd;
  const float t_hat = (t - r.bn_mean) * r.bn_rstd;
  const float du = r.gamma * t_hat + r.beta > 0.0 ? g : 0.0;
  const float dt = r.scale * (du - r.d_beta_m - t_hat * r.d_gamma_m);
  return vec2(t, dt);
}

void store(uint idx, float v) {
  if (RESIDUAL == 1u) v += ELEMENT(r, idx);
  if (ACCUMULATE == 1u) {
    dx[idx] += v;
  } else {
    dx[idx] = v;
  }
}

void store4(uint q, vec4 v) {
  if (RESIDUAL == 1u) v += QUAD(r, q);
  if (ACCUMULATE == 1u) {
    dx4[q] += v;
  } else {
    dx4[q] = v;
  }
}

// dx of the row with the IN's means of dt and dt·t (0 without an IN), scalars or quads.
void write_dx(RowConstants r, uint first, uint end, float mean_dt, float mean_dt_t) {
  const uint lid = gl_LocalInvocationID.x;
  if (QUADS == 1u) {
    for (uint q = first / 4u + lid; q < end / 4u; q += WG) {
      const vec4 xq = QUAD(x, q), gq = QUAD(dy, q);
      vec4 out_q;
      for (uint e = 0u; e < 4u; ++e) {
        const vec2 v = t_and_dt(r, xq[e], gq[e]);
        out_q[e] = HAS_IN == 1u ? (v.y - mean_dt - v.x * mean_dt_t) * r.in_rstd : v.y;
      }
      store4(q, out_q);
    }
  } else {
    for (uint idx = first + lid; idx < end; idx += WG) {
      const vec2 v = t_and_dt(r, ELEMENT(x, idx), ELEMENT(dy, idx));
      store(idx, HAS_IN == 1u ? (v.y - mean_dt - v.x * mean_dt_t) * r.in_rstd : v.y);
    }
  }
}

void main() {
  const uint row = gl_WorkGroupID.x;  // b·G + g
  const uint lid = gl_LocalInvocationID.x;
  const RowConstants r = row_constants(row, row % pc.channels);
  const uint first = row * pc.len, end = first + pc.len;
  if (HAS_IN == 0u) {
    write_dx(r, first, end, 0.0, 0.0);
    return;
  }
  float s_dt = 0.0, s_dt_t = 0.0;
  if (QUADS == 1u) {
    for (uint q = first / 4u + lid; q < end / 4u; q += WG) {
      const vec4 xq = QUAD(x, q), gq = QUAD(dy, q);
      for (uint e = 0u; e < 4u; ++e) {
        const vec2 v = t_and_dt(r, xq[e], gq[e]);
        s_dt += v.y;
        s_dt_t += v.y * v.x;
      }
    }
  } else {
    for (uint idx = first + lid; idx < end; idx += WG) {
      const vec2 v = t_and_dt(r, ELEMENT(x, idx), ELEMENT(dy, idx));
      s_dt += v.y;
      s_dt_t += v.y * v.x;
    }
  }
  const vec4 total = workgroup_sum(vec4(s_dt, s_dt_t, 0, 0));
  const float inv_l = 1.0 / float(pc.len);
  write_dx(r, first, end, total.x * inv_l, total.y * inv_l);
}
