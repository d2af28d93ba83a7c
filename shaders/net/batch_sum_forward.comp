#version 450
// Layer: conv1x1 backward (dW summed over the batch): layers/conv_ops.cpp; CPU reference
//   host/reference/conv1x1.cpp.
// Sum over the leading (batch) axis, in order b = 0, 1, … (deterministic):
//   y[j] = Σ_b x[b, j]
// Turns per-sample weight gradients dW_b = dY_b X_bᵀ (one batched matmul) into dW.
// Bindings:
//   0 x  B×S
//   1 y  S   output (overwritten)
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 1) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint batch;  // B
  uint size;   // S
} pc;

void main() {
  const uint j = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  if (j >= pc.size) return;
  float s = 0.0;
  for (uint b = 0u; b < pc.batch; ++b) s += x[b * pc.size + j];
  y[j] = s;
}
