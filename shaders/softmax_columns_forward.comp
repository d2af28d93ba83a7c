#version 450
// DiffUnpool's softmax over the clusters (PyTorch dim 1): for each sample b and point n,
//   s[b, k, n] = exp(z[b, k, n] − max_k z[b, ·, n]) / Σ_k exp(z[b, k, n] − max)
// One invocation per column (b, n), looping over k in order (deterministic); neighbouring
// invocations read neighbouring addresses, so every step of the loop is a coalesced load.
// z is also overwritten in place with e = exp(z − max) and the normalizer Σ_k e (compensated) goes to binding 2, for the unpooling product to divide once
// (why: softmax_rows_forward.comp).
// Bindings:
//   0 z     B×K×N; e on return
//   1 s     B×K×N   output
//   2 norm  B×N     output, Σ_k e[b, k, n]
layout(constant_id = 0) const uint WG = 64;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) buffer Z { float z[]; };
layout(set = 0, binding = 2) writeonly buffer Norm { float norm[]; };
layout(set = 0, binding = 1) writeonly buffer S { float s[]; };

layout(push_constant) uniform Push {
  uint batch;     // B
  uint clusters;  // K
  uint points;    // N
} pc;

void main() {
  const uint col = gl_GlobalInvocationID.x;
  if (col >= pc.batch * pc.points) return;
  const uint b = col / pc.points;
  const uint base = b * pc.clusters * pc.points + (col - b * pc.points);
  float m = -3.402823466e38;
  for (uint k = 0u; k < pc.clusters; ++k) m = max(m, z[base + k * pc.points]);
  precise float sum = 0.0, err = 0.0;  // Neumaier-compensated
  for (uint k = 0u; k < pc.clusters; ++k) {
    precise float e = exp(z[base + k * pc.points] - m);
    precise float t = sum + e;
    err += abs(sum) >= e ? (sum - t) + e : (e - t) + sum;
    sum = t;
  }
  precise float full = sum + err;
  const float inv = 1.0 / full;
  for (uint k = 0u; k < pc.clusters; ++k) {
    const float e = exp(z[base + k * pc.points] - m);
    s[base + k * pc.points] = e * inv;
    z[base + k * pc.points] = e;
  }
  norm[col] = full;
}
