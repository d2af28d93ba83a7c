#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: classification_loss: layers/eight_point_ops.cpp; CPU reference
//   host/reference/classification_loss.cpp; docs/derivations/losses.md.
// Per-sample sums of the balanced classification loss and of the precision/recall counts.
// Label c_i = +1 if ys_i < obj_geod_th else −1; per point ℓ_i = −log(σ(c_i z_i) + ε), the published
// function with ε = 2.2e-16, evaluated stably (net/activations.glsl, as the CPU reference does).
//   stats[b] = [Σ_pos ℓ, Σ_neg ℓ, #pos, #neg, #(z > 0 ∧ pos), #(z > 0), 0, 0]
// The host forms L_cls = mean_b(½ Σ_pos ℓ / max(#pos, 1) + ½ Σ_neg ℓ / max(#neg, 1)),
// precision and recall. One workgroup per sample; deterministic tree sums.
// Bindings:
//   0 logits  B×N
//   1 ys      B×N   ground-truth episym distance
//   2 stats   B×8   output
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Logits { float logits[]; };
layout(set = 0, binding = 1) readonly buffer Ys { float ys[]; };
layout(set = 0, binding = 2) writeonly buffer Stats { float stats[]; };

layout(push_constant) uniform Push {
  uint points;        // N
  float geod_th;      // obj_geod_th
} pc;

#include "net/activations.glsl"
#include "net/workgroup_sum.glsl"

void main() {
  const uint b = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  vec4 losses = vec4(0);  // Σ_pos ℓ, Σ_neg ℓ, #pos, #neg
  vec4 counts = vec4(0);  // #(pred ∧ pos), #pred
  for (uint n = lid; n < pc.points; n += WG) {
    const uint i = b * pc.points + n;
    const float z = logits[i];
    const bool positive = ys[i] < pc.geod_th;
    const bool predicted = z > 0.0;
    if (positive) {
      losses += vec4(neg_log_sigmoid_eps(z), 0, 1, 0);
    } else {
      losses += vec4(0, neg_log_sigmoid_eps(-z), 0, 1);
    }
    counts += vec4(predicted && positive ? 1.0 : 0.0, predicted ? 1.0 : 0.0, 0, 0);
  }
  losses = workgroup_sum(losses);
  counts = workgroup_sum(counts);
  if (lid == 0u) {
    stats[8u * b + 0u] = losses.x;
    stats[8u * b + 1u] = losses.y;
    stats[8u * b + 2u] = losses.z;
    stats[8u * b + 3u] = losses.w;
    stats[8u * b + 4u] = counts.x;
    stats[8u * b + 5u] = counts.y;
    stats[8u * b + 6u] = 0.0;
    stats[8u * b + 7u] = 0.0;
  }
}
