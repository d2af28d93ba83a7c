#version 450
// Layer: batch_norm across ranks (data-parallel training): layers/norm_ops.cpp; CPU reference
//   host/reference/batch_norm.cpp; docs/parallel.md.
// What the statistics kernels (channel_stats_forward with UPDATE_RUNNING = 0, norm_affine_forward
// with RANK_SYNC = 1) leave undone when the BatchNorm statistics are those of the global batch:
// once a host step has replaced each rank's statistics with the global ones, the running
// statistics are updated as PyTorch does (r ← (1 − m) r + m v, the variance unbiased by
// M/(M − 1) with M = count, the positions of the global batch), and with AFFINE the chain's
// affine map y = relu(a·x + s) per (b, g) is written exactly as norm_affine_forward writes it.
// One invocation per channel g.
// Bindings:
//   0 bn_mean      2×G     global statistics, hi parts read
//   1 bn_var       2×G     biased
//   2 running_mean G       updated
//   3 running_var  G
//   4 in_mean      2×B×G   read when AFFINE and HAS_IN (hi parts)
//   5 in_var       2×B×G
//   6 gamma        G       read when AFFINE
//   7 beta         G
//   8 affine       2×B×G   output when AFFINE: a[b·G + g], then s at B·G + b·G + g
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint AFFINE = 0;
layout(constant_id = 4) const uint HAS_IN = 0;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer BnMean { float bn_mean[]; };
layout(set = 0, binding = 1) readonly buffer BnVar { float bn_var[]; };
layout(set = 0, binding = 2) buffer RunningMean { float running_mean[]; };
layout(set = 0, binding = 3) buffer RunningVar { float running_var[]; };
layout(set = 0, binding = 4) readonly buffer InMean { float in_mean[]; };
layout(set = 0, binding = 5) readonly buffer InVar { float in_var[]; };
layout(set = 0, binding = 6) readonly buffer Gamma { float gamma[]; };
layout(set = 0, binding = 7) readonly buffer Beta { float beta[]; };
layout(set = 0, binding = 8) writeonly buffer Affine { float affine[]; };

layout(push_constant) uniform Push {
  uint batch;     // B, this rank's
  uint channels;  // G
  float count;    // M, positions of the global batch
  float in_eps, bn_eps, momentum;
} pc;

void main() {
  const uint g = gl_GlobalInvocationID.x, G = pc.channels, B = pc.batch;
  if (g >= G) return;
  const float mu_bn = bn_mean[g], var_bn = bn_var[g];
  const float unbiased = pc.count > 1.0 ? var_bn * pc.count / (pc.count - 1.0) : var_bn;
  running_mean[g] = (1.0 - pc.momentum) * running_mean[g] + pc.momentum * mu_bn;
  running_var[g] = (1.0 - pc.momentum) * running_var[g] + pc.momentum * unbiased;
  if (AFFINE == 0u) return;
  const float scale_bn = gamma[g] * inversesqrt(var_bn + pc.bn_eps);
  for (uint b = 0u; b < B; ++b) {
    float a = scale_bn, s = beta[g] - scale_bn * mu_bn;
    if (HAS_IN == 1u) {
      const float r = inversesqrt(in_var[b * G + g] + pc.in_eps);
      a = scale_bn * r;
      s -= a * in_mean[b * G + g];
    }
    affine[b * G + g] = a;
    affine[B * G + b * G + g] = s;
  }
}
