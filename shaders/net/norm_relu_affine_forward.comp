#version 450
// Layer: instance_norm → batch_norm → relu, fast precision mode: layers/norm_ops.cpp; CPU
//   reference host/reference/norm_act_conv.cpp; docs/derivations/instance_norm.md, batch_norm.md.
// y = relu(a[b,g]·x + s[b,g]) with the affine of norm_affine_forward.comp: the chain's output,
// where it must be stored (backward's recomputation of a convolution's input).
// One invocation per element, or per quad with QUADS = 1 (L a multiple of 4, both maps 16-byte
// aligned; the host checks); consecutive invocations read consecutive addresses.
// Bindings:
//   0 x       B×G×L
//   1 affine  2×B×G: a, then s
//   2 y       B×G×L   output
layout(constant_id = 0) const uint WG = 256;
layout(constant_id = 3) const uint QUADS = 0;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 0) readonly buffer X4 { vec4 x4[]; };
layout(set = 0, binding = 1) readonly buffer Affine { float affine[]; };
layout(set = 0, binding = 2) writeonly buffer Y { float y[]; };
layout(set = 0, binding = 2) writeonly buffer Y4 { vec4 y4[]; };

layout(push_constant) uniform Push {
  uint rows;  // B·G
  uint len;   // L
} pc;

void main() {
  const uint idx = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  const uint len = QUADS == 1u ? pc.len / 4u : pc.len;  // in elements or quads
  if (idx >= pc.rows * len) return;
  const uint row = idx / len;
  const float a = affine[row], s = affine[pc.rows + row];
  if (QUADS == 1u) {
    y4[idx] = max(fma(vec4(a), x4[idx], vec4(s)), vec4(0.0));
  } else {
    y[idx] = max(fma(a, x[idx], s), 0.0);
  }
}
