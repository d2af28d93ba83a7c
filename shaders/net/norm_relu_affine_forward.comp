#version 450
// Layer: instance_norm → batch_norm → relu, fast precision mode: layers/norm_ops.cpp; CPU
//   reference host/reference/norm_act_conv.cpp; docs/derivations/instance_norm.md, batch_norm.md.
// y = relu(a[b,g]·x + s[b,g]) with the affine of norm_affine_forward.comp: the chain's output,
// where it must be stored (backward's recomputation of a convolution's input).
// One invocation per element; consecutive invocations read consecutive addresses.
// Bindings:
//   0 x       B×G×L
//   1 affine  2×B×G: a, then s
//   2 y       B×G×L   output
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 1) readonly buffer Affine { float affine[]; };
layout(set = 0, binding = 2) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint rows;  // B·G
  uint len;   // L
} pc;

void main() {
  const uint idx = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  if (idx >= pc.rows * pc.len) return;
  const uint row = idx / pc.len;
  y[idx] = max(fma(affine[row], x[idx], affine[pc.rows + row]), 0.0);
}
