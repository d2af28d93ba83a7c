#version 450
// The pre-activation chain of OANet's blocks, applied without storing its intermediates:
//   t = HAS_IN ? (x − μ_in[b,g]) / √(σ²_in[b,g] + ε_in) : x        (InstanceNorm, no affine)
//   y = relu(γ_g (t − μ_bn[g]) / √(σ²_bn[g] + ε_bn) + β_g)         (BatchNorm, affine)
// μ_bn, σ²_bn are the batch statistics (training) or the running statistics (eval).
// One invocation per element; consecutive invocations read consecutive addresses.
// Bindings:
//   0 x        B×G×L
//   1 in_mean  B×G (read when HAS_IN)
//   2 in_var   B×G
//   3 bn_mean  G
//   4 bn_var   G
//   5 gamma    G
//   6 beta     G
//   7 y        B×G×L   output
layout(constant_id = 0) const uint WG = 256;
layout(constant_id = 3) const uint HAS_IN = 1;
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
  float in_eps;
  float bn_eps;
} pc;

void main() {
  const uint idx = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  if (idx >= pc.batch * pc.channels * pc.len) return;
  const uint row = idx / pc.len;  // b·G + g
  const uint g = row % pc.channels;
  float t = x[idx];
  if (HAS_IN == 1u) t = (t - in_mean[row]) / sqrt(in_var[row] + pc.in_eps);
  const float t_hat = (t - bn_mean[g]) / sqrt(bn_var[g] + pc.bn_eps);
  y[idx] = max(gamma[g] * t_hat + beta[g], 0.0);
}
