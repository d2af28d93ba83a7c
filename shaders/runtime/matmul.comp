#version 450
#extension GL_GOOGLE_include_directive : require
// Batched matrix multiply, the core of every 1×1 convolution and of its backward passes:
//   C[b] = op(A[b]) · op(B[b]) + beta · C[b]  (+ bias[m] with HAS_BIAS),   b < batch
// op(A) is M×K, op(B) is K×N, C is M×N; all row-major with leading dimensions. Conv forward:
// A = W (C_out×C_in, batch stride 0), B = X_b (C_in×N); dX = Wᵀ·dY (TRANS_A); dW_b = dY_b·X_bᵀ
// (TRANS_B). C is read only when beta != 0. Accumulation is float32, in k order.
// COMPENSATED (the _compensated variants): each product's rounding error (TwoProduct) and each
// sum's (TwoSum) are carried in a second float, the bias starts the sum and beta·C joins it, and the
// output is rounded once, so the dot products are nearly as accurate as in double (about 17
// flops per term instead of 1 fma), for products whose rounding later computations amplify.
// COL_DIVISOR (matmul_compensated_divided): B is a float pair, B + B_lo, and the result's column n
// of batch entry b is divided by the float pair divisor[2(b·N + n)] + divisor[2(b·N + n) + 1]:
// a ratio of float pairs, rounded once.
// B_AFFINE_RELU (matmul_bias_affine_relu): B is read as relu(scale·B + shift), with a scale and a
// shift per (batch entry b, row k of op(B)): a normalization and activation applied as the
// operand is loaded, so its result is never stored.
// Bindings:
//   0 a     op(A) storage, batch × (M×K or K×M)
//   1 b     op(B) storage, batch × (K×N or N×K)
//   2 c     batch × M×N   output (overwritten, or beta-accumulated)
//   3 bias  M             (matmul_bias only)
//   3 divisor batch × N × 2 (matmul_compensated_divided only)
//   4 b_lo  like b        (matmul_compensated_divided only)
//   4 b_affine  2 × batch × K: the scales, then the shifts (matmul_bias_affine_relu only)
// Workgroup: WG_X × WG_Y invocations, each computing TM×TN outputs strided by the workgroup
// (rows m0 + ty + i·WG_Y, cols n0 + tx + j·WG_X), so a workgroup covers (WG_Y·TM)×(WG_X·TN).
// BK = 0: register-blocked, operands read straight from the buffers (fastest where shared-memory
// barriers are expensive, e.g. lavapipe). BK > 0: operands staged through shared memory in K tiles
// of BK. The host picks per device (runtime/matmul.cpp); nothing assumes a subgroup size.
layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint WG_X = 16;
layout(constant_id = 1) const uint WG_Y = 8;
layout(constant_id = 3) const uint TM = 4;
layout(constant_id = 4) const uint TN = 4;
layout(constant_id = 5) const uint TRANS_A = 0;
layout(constant_id = 6) const uint TRANS_B = 0;
layout(constant_id = 7) const uint BK = 0;

#include "common/matmul_indexing.glsl"
#include "common/compensated.glsl"

layout(set = 0, binding = 0) readonly buffer A { float a[]; };
layout(set = 0, binding = 1) readonly buffer B { float b[]; };
layout(set = 0, binding = 2) buffer C { float c[]; };
#ifdef HAS_BIAS
layout(set = 0, binding = 3) readonly buffer Bias { float bias[]; };
#endif
#ifdef B_AFFINE_RELU
layout(set = 0, binding = 4) readonly buffer BAffine { float b_affine[]; };
#endif
#ifdef COL_DIVISOR
layout(set = 0, binding = 3) readonly buffer Divisor { float divisor[]; };
layout(set = 0, binding = 4) readonly buffer BLow { float b_lo[]; };
#endif

layout(push_constant) uniform Push {
  uint M, N, K;
  uint lda, ldb, ldc;
  uint stride_a, stride_b, stride_c;  // elements between batch entries (0: shared operand)
  uint offset_a, offset_b, offset_c, offset_bias;  // element offsets of batch entry 0
  float beta;
} pc;

const uint BM = WG_Y * TM;
const uint BN = WG_X * TN;
// One element when BK = 0 (register-blocked): the arrays are then unused.
shared float a_tile[BK * BM + 1];  // [k][m], BK×BM
shared float b_tile[BK * BN + 1];  // [k][n], BK×BN
#ifdef COL_DIVISOR
shared float b_lo_tile[BK * BN + 1];  // [k][n], BK×BN
#endif

float acc[TM][TN];
#ifdef COMPENSATED
float acc_err[TM][TN];  // the accumulated rounding errors of acc

// acc[i][j] += av[i]·bv[j] for the whole register tile, each product's rounding error
// (TwoProduct by Veltkamp splitting, each operand split once per k; not fma, which Vulkan may
// split into a rounded multiply and an add, as lavapipe does) and each sum's (TwoSum) into
// acc_err[i][j].
void accumulate_tile(float av[TM], float bv[TN]) {
  vec2 as[TM], bs[TN];
  for (uint i = 0; i < TM; ++i) as[i] = veltkamp_split(av[i]);
  for (uint j = 0; j < TN; ++j) bs[j] = veltkamp_split(bv[j]);
  for (uint i = 0; i < TM; ++i) {
    for (uint j = 0; j < TN; ++j) {
      precise float p = av[i] * bv[j];
      precise float p_err = ((as[i].x * bs[j].x - p) + as[i].x * bs[j].y + as[i].y * bs[j].x) +
                            as[i].y * bs[j].y;
      precise float s = acc[i][j] + p;
      precise float t = s - acc[i][j];
      precise float s_err = (acc[i][j] - (s - t)) + (p - t);
      acc[i][j] = s;
      acc_err[i][j] += p_err + s_err;
    }
  }
}

// The stored value of sum + err (+ beta·C, / divisor), rounded once: beta·C joins the compensated
// sum by TwoSum, and the quotient gets one correction step, q + (v − q·d)/d with the exact
// remainder and the divisor's low half, so dividing adds no rounding of its own.
float compensated_result(float sum, float err, uint at, uint divisor_at) {
  if (pc.beta != 0.0) {
    const vec2 s = two_sum(sum, pc.beta * c[at]);
    err += s.y;
    sum = s.x;
  }
  precise float v = sum + err;
#ifdef COL_DIVISOR
  precise float v_err = (sum - v) + err;
  const float d = divisor[2u * divisor_at], d_lo = divisor[2u * divisor_at + 1u];
  precise float q = v / d;
  const vec2 qd = two_product(q, d);
  precise float remainder = ((((v - qd.x) - qd.y) + v_err) - q * d_lo);
  q += remainder / d;
  return q;
#else
  return v;
#endif
}
#else
void accumulate_tile(float av[TM], float bv[TN]) {
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = fma(av[i], bv[j], acc[i][j]);
}
#endif

// Element (k, n) of op(B) of this workgroup's batch entry, as the product reads it.
float load_b(uint base_b, uint k, uint n) {
  const float v = b[b_index(base_b, k, n, pc.ldb)];
#ifdef B_AFFINE_RELU
  const uint row = gl_WorkGroupID.z * pc.K + k;
  return max(fma(b_affine[row], v, b_affine[gl_NumWorkGroups.z * pc.K + row]), 0.0);
#else
  return v;
#endif
}

void multiply_from_buffers(uint base_a, uint base_b, uint m0, uint n0) {
  const uint tx = gl_LocalInvocationID.x, ty = gl_LocalInvocationID.y;
  uint rows[TM], cols[TN];
  // Out-of-range rows/cols read a valid clamped element; their results are never stored.
  for (uint i = 0; i < TM; ++i) rows[i] = min(m0 + ty + i * WG_Y, pc.M - 1);
  for (uint j = 0; j < TN; ++j) cols[j] = min(n0 + tx + j * WG_X, pc.N - 1);
  for (uint k = 0; k < pc.K; ++k) {
    float av[TM], bv[TN];
    for (uint i = 0; i < TM; ++i) av[i] = a[a_index(base_a, rows[i], k, pc.lda)];
    for (uint j = 0; j < TN; ++j) bv[j] = load_b(base_b, k, cols[j]);
    accumulate_tile(av, bv);
#ifdef COL_DIVISOR
    for (uint j = 0; j < TN; ++j) bv[j] = b_lo[b_index(base_b, k, cols[j], pc.ldb)];
    for (uint i = 0; i < TM; ++i)
      for (uint j = 0; j < TN; ++j) acc_err[i][j] = fma(av[i], bv[j], acc_err[i][j]);
#endif
  }
}

void multiply_through_shared(uint base_a, uint base_b, uint m0, uint n0) {
  const uint tx = gl_LocalInvocationID.x, ty = gl_LocalInvocationID.y;
  const uint lane = gl_LocalInvocationIndex, lanes = WG_X * WG_Y;
  for (uint k0 = 0; k0 < pc.K; k0 += BK) {
    for (uint e = lane; e < BK * BM; e += lanes) {
      const uint kk = e / BM, mm = e % BM;
      const uint m = m0 + mm, k = k0 + kk;
      a_tile[e] = (m < pc.M && k < pc.K) ? a[a_index(base_a, m, k, pc.lda)] : 0.0;
    }
    for (uint e = lane; e < BK * BN; e += lanes) {
      const uint kk = e / BN, nn = e % BN;
      const uint n = n0 + nn, k = k0 + kk;
      b_tile[e] = (n < pc.N && k < pc.K) ? load_b(base_b, k, n) : 0.0;
#ifdef COL_DIVISOR
      b_lo_tile[e] = (n < pc.N && k < pc.K) ? b_lo[b_index(base_b, k, n, pc.ldb)] : 0.0;
#endif
    }
    barrier();
    for (uint kk = 0; kk < BK; ++kk) {
      float av[TM], bv[TN];
      for (uint i = 0; i < TM; ++i) av[i] = a_tile[kk * BM + ty + i * WG_Y];
      for (uint j = 0; j < TN; ++j) bv[j] = b_tile[kk * BN + tx + j * WG_X];
      accumulate_tile(av, bv);
#ifdef COL_DIVISOR
      for (uint j = 0; j < TN; ++j) bv[j] = b_lo_tile[kk * BN + tx + j * WG_X];
      for (uint i = 0; i < TM; ++i)
        for (uint j = 0; j < TN; ++j) acc_err[i][j] = fma(av[i], bv[j], acc_err[i][j]);
#endif
    }
    barrier();
  }
}

void main() {
  const uint batch = gl_WorkGroupID.z;
  const uint m0 = gl_WorkGroupID.y * BM, n0 = gl_WorkGroupID.x * BN;
  const uint base_a = pc.offset_a + batch * pc.stride_a;
  const uint base_b = pc.offset_b + batch * pc.stride_b;
  const uint base_c = pc.offset_c + batch * pc.stride_c;
#if defined(COMPENSATED) && defined(HAS_BIAS)
  // The bias starts the compensated sum, so the output is rounded once.
  for (uint i = 0; i < TM; ++i) {
    const float row_bias = bias[pc.offset_bias + min(m0 + gl_LocalInvocationID.y + i * WG_Y, pc.M - 1)];
    for (uint j = 0; j < TN; ++j) acc[i][j] = row_bias;
  }
#else
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;
#endif
#ifdef COMPENSATED
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc_err[i][j] = 0.0;
#endif
  if (BK == 0) {
    multiply_from_buffers(base_a, base_b, m0, n0);
  } else {
    multiply_through_shared(base_a, base_b, m0, n0);
  }
  for (uint i = 0; i < TM; ++i) {
    const uint m = m0 + gl_LocalInvocationID.y + i * WG_Y;
    if (m >= pc.M) break;
    for (uint j = 0; j < TN; ++j) {
      const uint n = n0 + gl_LocalInvocationID.x + j * WG_X;
      if (n >= pc.N) break;
      const uint at = base_c + m * pc.ldc + n;
#ifdef COMPENSATED
      c[at] = compensated_result(acc[i][j], acc_err[i][j], at, batch * pc.N + n);
#else
      float value = acc[i][j];
      if (pc.beta != 0.0) value = fma(pc.beta, c[at], value);
#ifdef HAS_BIAS
      value += bias[pc.offset_bias + m];
#endif
      c[at] = value;
#endif
    }
  }
}
