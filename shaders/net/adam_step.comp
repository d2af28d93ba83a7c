#version 450
// Layer: Adam: layers/optimizer_ops.cpp; CPU reference host/reference/adam.cpp;
//   docs/derivations/losses.md.
// One Adam update of the whole parameter arena, in PyTorch's form:
//   m ← β1 m + (1 − β1) g,   v ← β2 v + (1 − β2) g²,
//   p ← p − (lr / (1 − β1^t)) · m / (√v / √(1 − β2^t) + eps)
// skipped entirely (nothing written) when flag[0] ≠ 0 (a gradient was not finite). The
// hyper-parameters come from a buffer, so a recorded graph is replayed unchanged as t advances.
// Bindings:
//   0 p      n   read-write
//   1 g      n
//   2 m      n   read-write
//   3 v      n   read-write
//   4 hyper  [lr, β1, β2, eps, 1 − β1^t, √(1 − β2^t)]
//   5 flag   1 uint (finite_check_forward)
// One invocation per quad of elements (the four arenas 16-byte aligned; the host checks), and one
// more for the 0 to 3 elements past the last quad: a quarter of the load and store instructions
// of one per element, each a loop over the lanes on CPU devices.
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) buffer P { float p[]; };
layout(set = 0, binding = 0) buffer P4 { vec4 p4[]; };
layout(set = 0, binding = 1) readonly buffer G { float g[]; };
layout(set = 0, binding = 1) readonly buffer G4 { vec4 g4[]; };
layout(set = 0, binding = 2) buffer M { float m[]; };
layout(set = 0, binding = 2) buffer M4 { vec4 m4[]; };
layout(set = 0, binding = 3) buffer V { float v[]; };
layout(set = 0, binding = 3) buffer V4 { vec4 v4[]; };
layout(set = 0, binding = 4) readonly buffer Hyper { float hyper[]; };
layout(set = 0, binding = 5) readonly buffer Flag { uint flag[]; };

layout(push_constant) uniform Push {
  uint count;  // n
} pc;

// The update of one element or quad (T float or vec4): the same operations on every element.
#define ADAM_UPDATE(T, P, G, M, V, at)                                        \
  {                                                                          \
    const T gi = G[at];                                                      \
    const T mi = beta1 * M[at] + (1.0 - beta1) * gi;                         \
    const T vi = beta2 * V[at] + (1.0 - beta2) * gi * gi;                    \
    M[at] = mi;                                                              \
    V[at] = vi;                                                              \
    P[at] -= (lr / bias1) * mi / (sqrt(vi) / bias2_sqrt + eps);              \
  }

void main() {
  const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  const uint quads = pc.count / 4u;
  if (i > quads || flag[0] != 0u) return;
  const float lr = hyper[0], beta1 = hyper[1], beta2 = hyper[2], eps = hyper[3];
  const float bias1 = hyper[4], bias2_sqrt = hyper[5];
  if (i < quads) {
    ADAM_UPDATE(vec4, p4, g4, m4, v4, i)
  } else {
    for (uint e = 4u * quads; e < pc.count; ++e) ADAM_UPDATE(float, p, g, m, v, e)
  }
}
