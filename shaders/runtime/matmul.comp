#version 450
#extension GL_GOOGLE_include_directive : require
#ifdef HALF_C
#extension GL_EXT_shader_16bit_storage : require
#endif
#ifdef SUBGROUP_A
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_shuffle : require
#extension GL_KHR_shader_subgroup_vote : require
#endif
// Batched matrix multiply, the core of every 1×1 convolution and of its backward passes:
//   C[b] = op(A[b]) · op(B[b]) + beta · C[b]  (+ bias[m] with HAS_BIAS),   b < batch
// op(A) is M×K, op(B) is K×N, C is M×N; all row-major with leading dimensions. Conv forward:
// A = W (C_out×C_in, batch stride 0), B = X_b (C_in×N); dX = Wᵀ·dY (TRANS_A); dW_b = dY_b·X_bᵀ
// (TRANS_B). C is read only when beta != 0. Accumulation is float32, in k order.
// COMPENSATED (the _compensated variants): each product's rounding error (TwoProduct) and each
// sum's (TwoSum) are carried in a second float, the bias starts the sum and beta·C joins it, and the
// output is rounded once, so the dot products are nearly as accurate as in double (about 17
// flops per term instead of 1 fma), for products whose rounding later computations amplify.
// COL_DIVISOR (matmul_compensated_pair, matmul_pair, matmul_divisor): column n of entry b is
// divided by the float pair divisor[2(b·N + n)] + divisor[2(b·N + n) + 1], rounded once; B_LO (the
// pair variants): B is the float pair B + B_lo. Without COMPENSATED (CHUNKED_SUMS) the terms are
// summed by fma within each chunk of k (a subgroup's chunk in the register family, a single k
// elsewhere) and each chunk's sum joins the running sum by TwoSum: the error of a sum of at most
// SG terms, not of K (about 3 flops per term instead of 17; matmul_divisor: half the terms).
// B_AFFINE_RELU (matmul_affine_relu, matmul_bias_affine_relu): B is read as relu(scale·B + shift),
// with a scale and a shift per (batch entry b, stored row of B: row k of op(B), or column n with
// TRANS_B): a normalization and activation applied as the operand is loaded, so its result is
// never stored (the conv forward's input, and the same input in the backward's dW = dY·Xᵀ).
// ADDEND (matmul_bias_affine_relu_addend): C = op(A)·op(B) + bias + R, with R laid out like C
// (same offsets, strides and leading dimension) and added after the bias, as a separate residual
// add would: the fast conv of a residual block, whose sum is never stored twice.
// SUBGROUP_A (the subgroup variants): the register-blocked family shares A through
// subgroup shuffles (below); needs subgroup ballot, vote and shuffle.
// TEXEL_OPERANDS (the texel variants): A, B, B_lo and the addend are uniform texel buffers of
// RGBA32F quads instead of storage buffers (same bindings, same element offsets); the host picks
// the twin where the device can bind them so (runtime/matmul.cpp). The host views float16 operands
// as RGBA16F quads, which the same code reads as floats.
// HALF_C (the float16 variants): C is stored as float16 (rounded once from the float32 result; read
// as float where beta != 0), the --precision half maps; texel operands only.
// Bindings:
//   0 a     op(A) storage, batch × (M×K or K×M)
//   1 b     op(B) storage, batch × (K×N or N×K)
//   2 c     batch × M×N   output (overwritten, or beta-accumulated)
//   3 bias  M             (the bias variants)
//   3 divisor batch × N × 2 (the pair and divisor variants only)
//   4 b_lo  like b        (the pair variants only)
//   4 b_affine  2 × batch × (K, or N with TRANS_B): the scales, then the shifts (the affine_relu
//               variants only; binding 3 in matmul_affine_relu, which has no bias)
//   5 addend  like c (matmul_bias_affine_relu_addend only)
// Workgroup: WG_X × WG_Y invocations, each computing TM×TN outputs, so a workgroup covers
// (WG_Y·TM)×(WG_X·TN). Two families, picked per device by the host (runtime/matmul.cpp):
// BK > 0, shared-memory tiles (GPUs): operands staged through shared memory in K tiles of BK, each
//   lane loading consecutive addresses of the stored operand whatever the transposes (quads where
//   QUADS_A / QUADS_B allow); outputs strided by the workgroup (rows m0 + ty + i·WG_Y, columns
//   n0 + tx + j·WG_X), so shared-memory reads are conflict-free.
// BK = 0, register-blocked (CPU devices, where barriers are expensive and every buffer load inside
//   a loop is a per-lane loop): rows m0 + ty·TM + i, contiguous; with QUADS_B and op(B) not
//   transposed, lane tx owns the column quads tx + q·WG_X (consecutive lanes read consecutive
//   quads of a row of B), else columns n0 + tx + j·WG_X (each lane reads quads along k of its own
//   stored row of B). With SG > 0 (SUBGROUP_A, subgroups of SG lanes that share their rows), K is
//   walked in chunks of SG: the subgroup loads the chunk's A values once, one lane per element
//   (quads where QUADS_A allows), and every lane takes them by shuffles, so A costs 1/SG of the
//   loads; with plain accumulation each output is then written once per chunk (the sum runs in
//   a temporary, still in k order), not once per k, since a CPU device blends every write of a
//   loop-carried value with the loop's lane mask. Nothing assumes a subgroup size or layout: a
//   subgroup that is not full or spans rows takes the per-k path.
layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint WG_X = 16;
layout(constant_id = 1) const uint WG_Y = 8;
layout(constant_id = 3) const uint TM = 4;
layout(constant_id = 4) const uint TN = 4;
layout(constant_id = 5) const uint TRANS_A = 0;
layout(constant_id = 6) const uint TRANS_B = 0;
layout(constant_id = 7) const uint BK = 0;
// 1: the stored operand may be read as quads along its rows (aligned, rows a multiple of 4 long
// where a quad could cross one; the host checks). QUADS_C: the same for C, register family only.
layout(constant_id = 8) const uint QUADS_A = 0;
layout(constant_id = 9) const uint QUADS_B = 0;
layout(constant_id = 10) const uint QUADS_C = 0;
layout(constant_id = 11) const uint SG = 0;  // subgroup size sharing A (SUBGROUP_A), 0: none

#include "common/matmul_indexing.glsl"
#include "common/read_only_map.glsl"
#include "common/compensated.glsl"

// The operands (common/read_only_map.glsl: storage buffers, or texel buffers in the
// texel variants), read by ELEMENT(a, i) and QUAD(a, q).
READ_ONLY_MAP(a, 0)
READ_ONLY_MAP(b, 1)
#ifdef HALF_C
layout(set = 0, binding = 2) buffer C { float16_t c[]; };
layout(set = 0, binding = 2) buffer C4 { f16vec4 c4[]; };
#define C_ELEMENT(at) float(c[at])
#define C_QUAD(at) vec4(c4[at])
#define STORE_C(at, v) c[at] = float16_t(v)
#define STORE_C4(at, v) c4[at] = f16vec4(v)
#else
layout(set = 0, binding = 2) buffer C { float c[]; };
layout(set = 0, binding = 2) buffer C4 { vec4 c4[]; };
#define C_ELEMENT(at) c[at]
#define C_QUAD(at) c4[at]
#define STORE_C(at, v) c[at] = (v)
#define STORE_C4(at, v) c4[at] = (v)
#endif
#ifdef HAS_BIAS
layout(set = 0, binding = 3) readonly buffer Bias { float bias[]; };
#endif
#if defined(B_AFFINE_RELU) && defined(HAS_BIAS)
layout(set = 0, binding = 4) readonly buffer BAffine { float b_affine[]; };
#elif defined(B_AFFINE_RELU)
layout(set = 0, binding = 3) readonly buffer BAffine { float b_affine[]; };
#endif
#ifdef ADDEND
READ_ONLY_MAP(addend, 5)
#endif
#ifdef COL_DIVISOR
layout(set = 0, binding = 3) readonly buffer Divisor { float divisor[]; };
#endif
#ifdef B_LO
READ_ONLY_MAP(b_lo, 4)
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
// Tile rows are padded by one float, so that lanes storing down a column (the operand stored the
// other way) hit different banks. One element when BK = 0 (register-blocked): then unused.
const uint A_ROW = BM + 1, B_ROW = BN + 1;
shared float a_tile[BK * A_ROW + 1];  // [k][m], BK×BM
shared float b_tile[BK * B_ROW + 1];  // [k][n], BK×BN
#ifdef B_LO
shared float b_lo_tile[BK * B_ROW + 1];  // [k][n], BK×BN
#endif

#if defined(COL_DIVISOR) && !defined(COMPENSATED)
#define CHUNKED_SUMS
#endif
#if defined(COMPENSATED) || defined(COL_DIVISOR)
#define CARRIES_ERROR
#endif

float acc[TM][TN];
#ifdef CARRIES_ERROR
float acc_err[TM][TN];  // the accumulated rounding errors of acc, and the sum over B_lo
#endif

#ifdef COMPENSATED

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
#elif defined(CHUNKED_SUMS)
// acc[i][j] += sum into its running compensated sum (TwoSum: the addition's error is kept).
void add_chunk(uint i, uint j, float sum) {
  const vec2 s = two_sum(acc[i][j], sum);
  acc[i][j] = s.x;
  acc_err[i][j] += s.y;
}

// One k as a chunk of its own.
void accumulate_tile(float av[TM], float bv[TN]) {
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) add_chunk(i, j, av[i] * bv[j]);
}
#else
void accumulate_tile(float av[TM], float bv[TN]) {
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = fma(av[i], bv[j], acc[i][j]);
}
#endif

#ifdef CARRIES_ERROR

// The stored value of sum + err (+ beta·C, / divisor), rounded once: beta·C joins the compensated
// sum by TwoSum, and the quotient gets one correction step, q + (v − q·d)/d with the exact
// remainder and the divisor's low half, so dividing adds no rounding of its own.
float compensated_result(float sum, float err, uint at, uint divisor_at) {
  if (pc.beta != 0.0) {
    const vec2 s = two_sum(sum, pc.beta * C_ELEMENT(at));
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
#endif

#include "common/matmul_b_affine.glsl"

// Element (k, n) of op(B) of this workgroup's batch entry, as the product reads it.
float load_b(uint base_b, uint k, uint n) {
  return affine_relu(k, n, ELEMENT(b, b_index(base_b, k, n, pc.ldb)));
}

// ---- Register-blocked family (BK = 0) ----

uint reg_row(uint m0, uint i) { return m0 + (WG_Y == 1 ? 0u : gl_LocalInvocationID.y * TM) + i; }
bool column_quads() { return QUADS_B != 0 && TRANS_B == 0; }
uint reg_col(uint n0, uint j) {
  const uint tx = gl_LocalInvocationID.x;
  return column_quads() ? n0 + (tx + (j / 4) * WG_X) * 4 + j % 4 : n0 + tx + j * WG_X;
}

// One k: every invocation loads its own operands (the K tail, and subgroups that cannot share).
void multiply_step(uint base_a, uint base_b, uint rows[TM], uint cols[TN], uint k) {
  float av[TM], bv[TN];
  for (uint i = 0; i < TM; ++i) av[i] = ELEMENT(a, a_index(base_a, rows[i], k, pc.lda));
  for (uint j = 0; j < TN; ++j) bv[j] = load_b(base_b, k, cols[j]);
  accumulate_tile(av, bv);
#ifdef B_LO
  for (uint j = 0; j < TN; ++j) bv[j] = ELEMENT(b_lo, b_index(base_b, k, cols[j], pc.ldb));
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc_err[i][j] = fma(av[i], bv[j], acc_err[i][j]);
#endif
}

#ifdef SUBGROUP_A
const uint KC = SG == 0 ? 1 : SG;  // k per chunk: one per lane of the subgroup
const uint KQ = KC / 4;            // quads along k per chunk (QUADS_A: SG is a multiple of 4)

// Whether this subgroup is full and shares its rows, so that lane s can load A for k0 + s.
bool subgroup_shares_rows() {
  return SG != 0 && subgroupBallotBitCount(subgroupBallot(true)) == SG &&
         subgroupAllEqual(gl_LocalInvocationID.y);
}

// av[kk][i] = op(A)(rows[i], k0 + kk) for the chunk: each lane loads a distinct part once.
void load_a_chunk(uint base_a, uint m0, uint rows[TM], uint k0, out float av[KC][TM]) {
  const uint lane = gl_SubgroupInvocationID;
  if (QUADS_A != 0 && TRANS_A == 0) {
    // Four rows per pass; lane s loads the quad s % KQ along k of row s / KQ.
    for (uint p = 0; p < TM / 4; ++p) {
      const uint row = min(reg_row(m0, 4 * p + lane / KQ), pc.M - 1);
      const vec4 q = QUAD(a, (base_a + row * pc.lda + k0) / 4 + lane % KQ);
      for (uint kk = 0; kk < KC; ++kk)
        for (uint r = 0; r < 4; ++r) av[kk][4 * p + r] = subgroupShuffle(q[kk % 4], r * KQ + kk / 4);
    }
  } else if (QUADS_A != 0) {
    // op(A) transposed: lane s loads four consecutive rows at k0 + s (M is a multiple of 4).
    for (uint p = 0; p < TM / 4; ++p) {
      const uint row = min(reg_row(m0, 4 * p), pc.M - 4);
      const vec4 q = QUAD(a, (base_a + (k0 + lane) * pc.lda + row) / 4);
      for (uint kk = 0; kk < KC; ++kk)
        for (uint r = 0; r < 4; ++r) av[kk][4 * p + r] = subgroupShuffle(q[r], kk);
    }
  } else {
    for (uint i = 0; i < TM; ++i) {
      const float v = ELEMENT(a, a_index(base_a, rows[i], k0 + lane, pc.lda));
      for (uint kk = 0; kk < KC; ++kk) av[kk][i] = subgroupShuffle(v, kk);
    }
  }
}

// The B_AFFINE_RELU scale and shift of row k0 + kk of op(B), loaded once per chunk (rows of the
// stored B along k; with TRANS_B they are per column: affine_cols).
void load_affine_chunk(uint k0, out vec2 affine[KC]) {
#ifdef B_AFFINE_RELU
  if (TRANS_B == 0) {
    const vec2 mine = b_affine_of(k0 + gl_SubgroupInvocationID);
    for (uint kk = 0; kk < KC; ++kk) affine[kk] = subgroupShuffle(mine, kk);
    return;
  }
#endif
  for (uint kk = 0; kk < KC; ++kk) affine[kk] = vec2(1.0, 0.0);
}

// bv[kk][j] = op(S)(k0 + kk, cols[j]) for S = B (affine-mapped: per k from |affine|, or per column
// from |affine_cols| with TRANS_B) or its low half.
#define LOAD_B_CHUNK(NAME, S, MAP)                                                             \
  void NAME(uint base_b, uint cols[TN], uint k0, vec2 affine[KC], vec2 affine_cols[TN],        \
            out float bv[KC][TN]) {                                                            \
    if (QUADS_B != 0 && TRANS_B == 0) {                                                       \
      for (uint kk = 0; kk < KC; ++kk) {                                                       \
        const uint row = (base_b + (k0 + kk) * pc.ldb) / 4;                                    \
        for (uint q = 0; q < TN / 4; ++q) {                                                    \
          const vec4 v = QUAD(S, row + cols[4 * q] / 4);                                        \
          for (uint e = 0; e < 4; ++e) bv[kk][4 * q + e] = MAP(v[e], kk, 4 * q + e);           \
        }                                                                                      \
      }                                                                                        \
    } else if (QUADS_B != 0) {                                                                 \
      for (uint j = 0; j < TN; ++j)                                                            \
        for (uint q = 0; q < KQ; ++q) {                                                        \
          const vec4 v = QUAD(S, (base_b + cols[j] * pc.ldb + k0) / 4 + q);                     \
          for (uint e = 0; e < 4; ++e) {                                                       \
            const uint kk = 4 * q + e;                                                         \
            bv[kk][j] = MAP(v[e], kk, j);                                                      \
          }                                                                                    \
        }                                                                                      \
    } else {                                                                                   \
      for (uint kk = 0; kk < KC; ++kk)                                                         \
        for (uint j = 0; j < TN; ++j) {                                                        \
          const float v = ELEMENT(S, b_index(base_b, k0 + kk, cols[j], pc.ldb));                 \
          bv[kk][j] = MAP(v, kk, j);                                                           \
        }                                                                                      \
    }                                                                                          \
  }
#define AFFINE_RELU_MAP(v, kk, j)                                                  \
  (TRANS_B != 0 ? max(fma(affine_cols[j].x, (v), affine_cols[j].y), 0.0)       \
                : max(fma(affine[kk].x, (v), affine[kk].y), 0.0))
#define IDENTITY_MAP(v, kk, j) (v)
#ifdef B_AFFINE_RELU
LOAD_B_CHUNK(load_b_chunk, b, AFFINE_RELU_MAP)
#else
LOAD_B_CHUNK(load_b_chunk, b, IDENTITY_MAP)
#endif
#ifdef B_LO
LOAD_B_CHUNK(load_b_lo_chunk, b_lo, IDENTITY_MAP)
#endif

// KC values of k: each output is read and written once per chunk, summed in k order.
void multiply_chunk(uint base_a, uint base_b, uint m0, uint rows[TM], uint cols[TN],
                    vec2 affine_cols[TN], uint k0) {
  float av[KC][TM], bv[KC][TN];
  vec2 affine[KC];
  load_a_chunk(base_a, m0, rows, k0, av);
  load_affine_chunk(k0, affine);
  load_b_chunk(base_b, cols, k0, affine, affine_cols, bv);
#ifdef COMPENSATED
  for (uint kk = 0; kk < KC; ++kk) accumulate_tile(av[kk], bv[kk]);
#else
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) {
#ifdef CHUNKED_SUMS
      float sum = 0.0;
      for (uint kk = 0; kk < KC; ++kk) sum = fma(av[kk][i], bv[kk][j], sum);
      add_chunk(i, j, sum);
#else
      float sum = acc[i][j];
      for (uint kk = 0; kk < KC; ++kk) sum = fma(av[kk][i], bv[kk][j], sum);
      acc[i][j] = sum;
#endif
    }
#endif
#ifdef B_LO
  load_b_lo_chunk(base_b, cols, k0, affine, affine_cols, bv);
  for (uint kk = 0; kk < KC; ++kk)
    for (uint i = 0; i < TM; ++i)
      for (uint j = 0; j < TN; ++j) acc_err[i][j] = fma(av[kk][i], bv[kk][j], acc_err[i][j]);
#endif
}
#endif

void multiply_registers(uint base_a, uint base_b, uint m0, uint n0) {
  uint rows[TM], cols[TN];
  // Out-of-range rows/cols read a valid clamped element; their results are never stored.
  for (uint i = 0; i < TM; ++i) rows[i] = min(reg_row(m0, i), pc.M - 1);
  for (uint j = 0; j < TN; ++j) cols[j] = min(reg_col(n0, j), pc.N - 1);
  uint k = 0;
#ifdef SUBGROUP_A
  vec2 affine_cols[TN];  // B_AFFINE_RELU with TRANS_B: constant along k, loaded once
  for (uint j = 0; j < TN; ++j) {
    affine_cols[j] = TRANS_B != 0 ? b_affine_of(cols[j]) : vec2(1.0, 0.0);
  }
  if (subgroup_shares_rows())
    for (; k + KC <= pc.K; k += KC) multiply_chunk(base_a, base_b, m0, rows, cols, affine_cols, k);
#endif
  for (; k < pc.K; ++k) multiply_step(base_a, base_b, rows, cols, k);
}

// ---- Shared-memory tiled family (BK > 0) ----

// Element (m, k) of op(A) for the tile, 0 outside the matrix.
float a_or_zero(uint base_a, uint m, uint k) {
  return (m < pc.M && k < pc.K) ? ELEMENT(a, a_index(base_a, m, k, pc.lda)) : 0.0;
}

// The K tile from k0 of op(A) into a_tile[kk][mm]: consecutive lanes read consecutive addresses of
// the stored A (along k, or along m when transposed), four at a time with QUADS_A.
void stage_a(uint base_a, uint m0, uint k0) {
  const uint lane = gl_LocalInvocationIndex, lanes = WG_X * WG_Y;
  const uint run = TRANS_A != 0 ? BM : BK;  // stored-row length inside the tile
  const uint step = QUADS_A != 0 ? 4 : 1;
  for (uint e = lane; e < BK * BM / step; e += lanes) {
    const uint along = (e % (run / step)) * step, across = e / (run / step);
    const uint mm = TRANS_A != 0 ? along : across, kk = TRANS_A != 0 ? across : along;
    const uint m = m0 + mm, k = k0 + kk;
    const bool whole = TRANS_A != 0 ? (k < pc.K && m + 3 < pc.M) : (m < pc.M && k + 3 < pc.K);
    if (QUADS_A != 0 && whole) {
      const vec4 v = QUAD(a, a_index(base_a, m, k, pc.lda) / 4);
      for (uint s = 0; s < 4; ++s) {
        if (TRANS_A != 0) a_tile[kk * A_ROW + mm + s] = v[s];
        else a_tile[(kk + s) * A_ROW + mm] = v[s];
      }
    } else {
      for (uint s = 0; s < step; ++s) {
        if (TRANS_A != 0) a_tile[kk * A_ROW + mm + s] = a_or_zero(base_a, m + s, k);
        else a_tile[(kk + s) * A_ROW + mm] = a_or_zero(base_a, m, k + s);
      }
    }
  }
}

// The K tile from k0 of op(S) (S = B, affine-mapped, or its low half) into TILE[kk][nn], as
// stage_a: consecutive lanes read consecutive addresses of the stored operand.
#define STAGE_B(NAME, TILE, S, MAP)                                                             \
  void NAME(uint base_b, uint n0, uint k0) {                                                    \
    const uint lane = gl_LocalInvocationIndex, lanes = WG_X * WG_Y;                             \
    const uint run = TRANS_B != 0 ? BK : BN;                                                    \
    const uint step = QUADS_B != 0 ? 4 : 1;                                                     \
    for (uint e = lane; e < BK * BN / step; e += lanes) {                                       \
      const uint along = (e % (run / step)) * step, across = e / (run / step);                  \
      const uint nn = TRANS_B != 0 ? across : along, kk = TRANS_B != 0 ? along : across;        \
      const uint n = n0 + nn, k = k0 + kk;                                                      \
      const bool whole = TRANS_B != 0 ? (n < pc.N && k + 3 < pc.K) : (k < pc.K && n + 3 < pc.N); \
      vec4 v = vec4(0.0);                                                                       \
      if (QUADS_B != 0 && whole) {                                                              \
        v = QUAD(S, b_index(base_b, k, n, pc.ldb) / 4);                                          \
      } else {                                                                                  \
        for (uint s = 0; s < step; ++s) {                                                       \
          const uint ks = TRANS_B != 0 ? k + s : k, ns = TRANS_B != 0 ? n : n + s;              \
          if (ks < pc.K && ns < pc.N) v[s] = ELEMENT(S, b_index(base_b, ks, ns, pc.ldb));         \
        }                                                                                       \
      }                                                                                         \
      for (uint s = 0; s < step; ++s) {                                                         \
        const uint ks = TRANS_B != 0 ? kk + s : kk, ns = TRANS_B != 0 ? nn : nn + s;            \
        const bool inside = k0 + ks < pc.K && n0 + ns < pc.N;                                   \
        TILE[ks * B_ROW + ns] = inside ? MAP(k0 + ks, n0 + ns, v[s]) : 0.0;                     \
      }                                                                                         \
    }                                                                                           \
  }
#define IDENTITY_AT(k, n, v) (v)
STAGE_B(stage_b, b_tile, b, affine_relu)
#ifdef B_LO
STAGE_B(stage_b_lo, b_lo_tile, b_lo, IDENTITY_AT)
#endif

void multiply_through_shared(uint base_a, uint base_b, uint m0, uint n0) {
  const uint tx = gl_LocalInvocationID.x, ty = gl_LocalInvocationID.y;
  for (uint k0 = 0; k0 < pc.K; k0 += BK) {
    stage_a(base_a, m0, k0);
    stage_b(base_b, n0, k0);
#ifdef B_LO
    stage_b_lo(base_b, n0, k0);
#endif
    barrier();
    for (uint kk = 0; kk < BK; ++kk) {
      float av[TM], bv[TN];
      for (uint i = 0; i < TM; ++i) av[i] = a_tile[kk * A_ROW + ty + i * WG_Y];
      for (uint j = 0; j < TN; ++j) bv[j] = b_tile[kk * B_ROW + tx + j * WG_X];
      accumulate_tile(av, bv);
#ifdef B_LO
      for (uint j = 0; j < TN; ++j) bv[j] = b_lo_tile[kk * B_ROW + tx + j * WG_X];
      for (uint i = 0; i < TM; ++i)
        for (uint j = 0; j < TN; ++j) acc_err[i][j] = fma(av[i], bv[j], acc_err[i][j]);
#endif
    }
    barrier();
  }
}

// ---- Output ----

// The output element (row, column) that acc[i][j] holds.
uint out_row(uint m0, uint i) { return BK == 0 ? reg_row(m0, i) : m0 + gl_LocalInvocationID.y + i * WG_Y; }
uint out_col(uint n0, uint j) { return BK == 0 ? reg_col(n0, j) : n0 + gl_LocalInvocationID.x + j * WG_X; }

// acc[i][j] (+ beta·C, + bias, + the addend) as stored; plain accumulation.
float plain_result(uint i, uint j, float old, float row_bias, float extra) {
  float value = acc[i][j];
  if (pc.beta != 0.0) value = fma(pc.beta, old, value);
#ifdef ADDEND
  return (value + row_bias) + extra;
#else
  return value + row_bias;
#endif
}

void store(uint base_c, uint m0, uint n0) {
  for (uint i = 0; i < TM; ++i) {
    const uint m = out_row(m0, i);
    if (m >= pc.M) break;
#if defined(HAS_BIAS) && !defined(COMPENSATED)
    const float row_bias = bias[pc.offset_bias + m];
#else
    const float row_bias = 0.0;  // (the compensated sum started from the bias)
#endif
#ifndef CARRIES_ERROR
    if (BK == 0 && QUADS_C != 0) {
      // Column quads of a row of C (N, ldc and the offsets are multiples of 4).
      for (uint q = 0; q < TN / 4; ++q) {
        const uint n = out_col(n0, 4 * q);
        if (n >= pc.N) break;
        const uint at = (base_c + m * pc.ldc + n) / 4;
        const vec4 old = pc.beta != 0.0 ? C_QUAD(at) : vec4(0.0);
#ifdef ADDEND
        const vec4 extra = QUAD(addend, at);
#else
        const vec4 extra = vec4(0.0);
#endif
        vec4 value;
        for (uint e = 0; e < 4; ++e) {
          value[e] = plain_result(i, 4 * q + e, old[e], row_bias, extra[e]);
        }
        STORE_C4(at, value);
      }
      continue;
    }
#endif
    for (uint j = 0; j < TN; ++j) {
      const uint n = out_col(n0, j);
      if (n >= pc.N) break;
      const uint at = base_c + m * pc.ldc + n;
#ifdef CARRIES_ERROR
      STORE_C(at, compensated_result(acc[i][j], acc_err[i][j], at, gl_WorkGroupID.z * pc.N + n));
#else
#ifdef ADDEND
      const float extra = ELEMENT(addend, at);
#else
      const float extra = 0.0;
#endif
      STORE_C(at, plain_result(i, j, pc.beta != 0.0 ? C_ELEMENT(at) : 0.0, row_bias, extra));
#endif
    }
  }
}

void main() {
  const uint batch = gl_WorkGroupID.z;
  // Register-blocked: consecutive workgroups walk M, so they share a block of B's columns while
  // it is in the cache; tiled: they walk N.
  const uint m0 = (BK == 0 ? gl_WorkGroupID.x : gl_WorkGroupID.y) * BM;
  const uint n0 = (BK == 0 ? gl_WorkGroupID.y : gl_WorkGroupID.x) * BN;
  const uint base_a = pc.offset_a + batch * pc.stride_a;
  const uint base_b = pc.offset_b + batch * pc.stride_b;
  const uint base_c = pc.offset_c + batch * pc.stride_c;
#if defined(COMPENSATED) && defined(HAS_BIAS)
  // The bias starts the compensated sum, so the output is rounded once.
  for (uint i = 0; i < TM; ++i) {
    const float row_bias = bias[pc.offset_bias + min(out_row(m0, i), pc.M - 1)];
    for (uint j = 0; j < TN; ++j) acc[i][j] = row_bias;
  }
#else
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;
#endif
#ifdef CARRIES_ERROR
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc_err[i][j] = 0.0;
#endif
  if (BK == 0) {
    multiply_registers(base_a, base_b, m0, n0);
  } else {
    multiply_through_shared(base_a, base_b, m0, n0);
  }
  store(base_c, m0, n0);
}
