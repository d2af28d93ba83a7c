#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: classification_loss: layers/eight_point_ops.cpp; CPU reference
//   host/reference/classification_loss.cpp; docs/derivations/losses.md.
// Gradient of weight · L_cls (classification_loss_forward) with respect to the logits, added to dz:
//   dz_i += weight / B · ½ / max(#pos_b, 1) · ℓ'(z_i)      for a positive (c = +1),
//   dz_i −= weight / B · ½ / max(#neg_b, 1) · ℓ'(−z_i)     for a negative (c = −1),
// with ℓ'(z) = −σ(z)σ(−z)/(σ(z) + ε) (net/activations.glsl). |weight| is loss_classif.
// Bindings:
//   0 logits  B×N
//   1 ys      B×N
//   2 stats   B×8   from classification_loss_forward (counts)
//   3 dz      B×N   read-write
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Logits { float logits[]; };
layout(set = 0, binding = 1) readonly buffer Ys { float ys[]; };
layout(set = 0, binding = 2) readonly buffer Stats { float stats[]; };
layout(set = 0, binding = 3) buffer Dz { float dz[]; };

layout(push_constant) uniform Push {
  uint batch;     // B
  uint points;    // N
  float geod_th;  // obj_geod_th
  float weight;   // loss_classif
} pc;

#include "net/activations.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.batch * pc.points) return;
  const uint b = i / pc.points;
  const float z = logits[i];
  const float scale = pc.weight / float(pc.batch) * 0.5;
  float g;
  if (ys[i] < pc.geod_th) {
    g = scale / max(stats[8u * b + 2u], 1.0) * neg_log_sigmoid_eps_derivative(z);
  } else {
    g = -scale / max(stats[8u * b + 3u], 1.0) * neg_log_sigmoid_eps_derivative(-z);
  }
  dz[i] += g;
}
