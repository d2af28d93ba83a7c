// Element addressing for matmul.comp: row-major storage with leading dimensions, a batch stride and
// an element offset per operand, and optional transposes (spec constants TRANS_A, TRANS_B).
//   op(A)(m, k) = TRANS_A ? A[k*lda + m] : A[m*lda + k]
//   op(B)(k, n) = TRANS_B ? B[n*ldb + k] : B[k*ldb + n]
#ifndef OANET_MATMUL_INDEXING_GLSL
#define OANET_MATMUL_INDEXING_GLSL

uint a_index(uint base, uint m, uint k, uint lda) {
  return TRANS_A != 0 ? base + k * lda + m : base + m * lda + k;
}
uint b_index(uint base, uint k, uint n, uint ldb) {
  return TRANS_B != 0 ? base + n * ldb + k : base + k * ldb + n;
}

#endif
