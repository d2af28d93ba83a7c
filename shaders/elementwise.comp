#version 450
// Elementwise binary kernel, the operation chosen by specialization constant OP:
//   OP 0  axpby          y = alpha·a + beta·b   (add, subtract, scale, copy)
//   OP 1  multiply       y = a · b
//   OP 2  relu           y = max(a, 0)          (b unused; bind a again)
//   OP 3  relu backward  y = b > 0 ? a : 0      (a = d_out, b = the forward input)
// y may be the same buffer range as a or b (in place).
// Bindings:
//   0 a  n
//   1 b  n
//   2 y  n   output
layout(local_size_x_id = 0) in;
layout(constant_id = 0) const uint WG = 256;
layout(constant_id = 3) const uint OP = 0;

layout(set = 0, binding = 0) readonly buffer A { float a[]; };
layout(set = 0, binding = 1) readonly buffer B { float b[]; };
layout(set = 0, binding = 2) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint n;
  float alpha, beta;
} pc;

void main() {
  // 2-D grid so that n may exceed 65535 workgroups of WG.
  const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  if (i >= pc.n) return;
  float value;
  if (OP == 0) value = pc.alpha * a[i] + pc.beta * b[i];
  else if (OP == 1) value = a[i] * b[i];
  else if (OP == 2) value = max(a[i], 0.0);
  else value = b[i] > 0.0 ? a[i] : 0.0;
  y[i] = value;
}
