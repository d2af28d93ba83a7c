// B_AFFINE_RELU for the matmul kernels (runtime/matmul.comp, runtime/matmul_cooperative.comp):
// op(B) read as relu(scale·B + shift), with a scale and a shift per (batch entry b, stored row of
// B: row k of op(B), or column n with TRANS_B). The including shader declares pc (M, N, K, ...),
// TRANS_B and, under B_AFFINE_RELU, the binding b_affine[]: 2 × batch × rows, the scales then the
// shifts.
#ifndef OANET_MATMUL_B_AFFINE_GLSL
#define OANET_MATMUL_B_AFFINE_GLSL

// The scale and shift of stored row |row| of B, this workgroup's batch entry.
vec2 b_affine_of(uint row) {
#ifdef B_AFFINE_RELU
  const uint rows = TRANS_B != 0 ? pc.N : pc.K;
  const uint at = gl_WorkGroupID.z * rows + row;
  return vec2(b_affine[at], b_affine[gl_NumWorkGroups.z * rows + at]);
#else
  return vec2(1.0, 0.0);
#endif
}

// Element (k, n) of op(B) as the product reads it: relu(scale·v + shift) under B_AFFINE_RELU.
float affine_relu(uint k, uint n, float v) {
#ifdef B_AFFINE_RELU
  const vec2 affine = b_affine_of(TRANS_B != 0 ? n : k);
  return max(fma(affine.x, v, affine.y), 0.0);
#else
  return v;
#endif
}

#endif
