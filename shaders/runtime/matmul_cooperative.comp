#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_16bit_storage : require
#ifdef NV_FRAGMENTS
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_memory_scope_semantics : require
#extension GL_NV_cooperative_matrix : require
#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require
#endif
// The cooperative-matrix twin of matmul.comp for --precision half's forward products, whose C is
// a float16 map:
//   C[b] = op(A[b]) · op(B[b]) + beta · C[b] + bias[m]  (+ R with ADDEND),   b < batch
// with B read as relu(scale·B + shift) under B_AFFINE_RELU (common/matmul_b_affine.glsl): the
// variants matmul_bias, matmul_bias_affine_relu and matmul_bias_affine_relu_addend of
// matmul.comp, with the same bindings, push constants and results, except that op(A) and op(B)
// (after the affine-ReLU map) are rounded to float16 as they are staged: the fragments multiply
// float16 values, exactly, and accumulate in float32.
// NV_FRAGMENTS (the nvidia variants): VK_NV_cooperative_matrix fragments, one subgroup each,
//   float16 A and B, float32 accumulators (the device lists the shape LM×LN×LK;
//   runtime/matmul_cooperative.cpp checks). Without it (the emulated variants, built into the tests only) the
//   three fragment operations are written out in plain GLSL, each owner's LANES invocations
//   holding LM·LN/LANES accumulators: the same tiling, staging and epilogue on any device, to test
//   them where there is no extension (tune_matmul never picks it: it is as slow as it looks).
// Workgroup: WARPS_M × WARPS_N fragment owners (subgroups) of LANES invocations, each holding
// FM × FN accumulator fragments, so a workgroup covers BM × BN = (WARPS_M·FM·LM) × (WARPS_N·FN·LN)
// of C; K is staged through shared memory BK = KSTEPS·LK at a time, zero outside the matrix (so
// any shape works), consecutive lanes reading consecutive addresses of the stored operands (quads
// where the host allows). The accumulators go through shared memory once at the end, where every
// lane applies beta, the bias and the addend and writes consecutive elements of C, inside the
// matrix only.
// Bindings: those of matmul.comp's bias variants (0 a, 1 b, 2 c float16, 3 bias, 4 b_affine,
// 5 addend); A, B and the addend are texel buffers (the *_texel twins' READ_ONLY_MAP).
// Dispatch: (ceil(N/BN), ceil(M/BM), batch), local size LANES·WARPS_M·WARPS_N.
layout(local_size_x_id = 0, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 3) const uint LM = 16;  // fragment shape: LM×LK · LK×LN
layout(constant_id = 4) const uint LN = 16;
layout(constant_id = 5) const uint LK = 16;
layout(constant_id = 6) const uint FM = 2;  // accumulator fragments per owner, along M and N
layout(constant_id = 7) const uint FN = 2;
layout(constant_id = 8) const uint WARPS_M = 2;  // fragment owners per workgroup, along M and N
layout(constant_id = 9) const uint WARPS_N = 2;
layout(constant_id = 10) const uint KSTEPS = 2;  // fragment steps along K per staged tile
layout(constant_id = 11) const uint TRANS_A = 0;
layout(constant_id = 12) const uint TRANS_B = 0;
layout(constant_id = 13) const uint LANES = 32;  // invocations per owner: the subgroup size
// 1: the stored operand may be read as aligned quads along its rows (the host checks, as for
// matmul.comp's QUADS_A and QUADS_B); the tiles' runs (BM, BN, BK) are multiples of 4.
layout(constant_id = 14) const uint QUADS_A = 0;
layout(constant_id = 15) const uint QUADS_B = 0;

#define TEXEL_OPERANDS 1
#include "common/matmul_indexing.glsl"
#include "common/read_only_map.glsl"

READ_ONLY_MAP(a, 0)
READ_ONLY_MAP(b, 1)
layout(set = 0, binding = 2) buffer C { float16_t c[]; };
layout(set = 0, binding = 3) readonly buffer Bias { float bias[]; };
#ifdef B_AFFINE_RELU
layout(set = 0, binding = 4) readonly buffer BAffine { float b_affine[]; };
#endif
#ifdef ADDEND
READ_ONLY_MAP(addend, 5)
#endif

layout(push_constant) uniform Push {
  uint M, N, K;
  uint lda, ldb, ldc;
  uint stride_a, stride_b, stride_c;  // elements between batch entries (0: shared operand)
  uint offset_a, offset_b, offset_c, offset_bias;  // element offsets of batch entry 0
  float beta;
} pc;

#include "common/matmul_b_affine.glsl"

const uint INVOCATIONS = LANES * WARPS_M * WARPS_N;
const uint BM = WARPS_M * FM * LM, BN = WARPS_N * FN * LN, BK = KSTEPS * LK;
// Row strides of the shared tiles, padded by 8 elements (16 bytes of float16) and the
// accumulators' by 4 floats: fragment loads and stores need 16-byte-aligned rows, and the skew
// spreads a fragment's rows over the banks.
const uint A_STRIDE = BK + 8, B_STRIDE = BN + 8, C_STRIDE = BN + 4;

#ifdef NV_FRAGMENTS
#define tile_t float16_t
#define A_FRAGMENT fcoopmatNV<16, gl_ScopeSubgroup, LM, LK>
#define B_FRAGMENT fcoopmatNV<16, gl_ScopeSubgroup, LK, LN>
#define ACCUMULATOR fcoopmatNV<32, gl_ScopeSubgroup, LM, LN>
#define OWNER gl_SubgroupID
#else
#define tile_t float
// An owner's share of one LM×LN accumulator: element lane + t·LANES of the fragment, row-major.
#define ACCUMULATOR float[LM * LN / LANES]
#define OWNER (gl_LocalInvocationIndex / LANES)
#endif

shared tile_t a_tile[BM * A_STRIDE];  // [m][k]
shared tile_t b_tile[BK * B_STRIDE];  // [k][n]
shared float c_tile[BM * C_STRIDE];   // [m][n], the accumulators at the end

ACCUMULATOR acc[FM][FN];

// A value of an operand as the fragments hold it: rounded to float16.
tile_t staged(float v) {
#ifdef NV_FRAGMENTS
  return float16_t(v);
#else
  return unpackHalf2x16(packHalf2x16(vec2(v, 0.0))).x;
#endif
}

// The K tile from k0 of op(A) into a_tile, zero outside the matrix: consecutive lanes read
// consecutive addresses of the stored A (along k, or along m when transposed), a quad each with
// QUADS_A where the quad lies inside the matrix.
void stage_a(uint base_a, uint m0, uint k0) {
  const uint run = TRANS_A != 0 ? BM : BK;  // tile elements along a stored row
  const uint step = QUADS_A != 0 ? 4 : 1;
  for (uint e = gl_LocalInvocationIndex; e < BM * BK / step; e += INVOCATIONS) {
    const uint along = (e % (run / step)) * step, across = e / (run / step);
    const uint mm = TRANS_A != 0 ? along : across, kk = TRANS_A != 0 ? across : along;
    const uint m = m0 + mm, k = k0 + kk;
    const bool whole = TRANS_A != 0 ? k < pc.K && m + 3 < pc.M : m < pc.M && k + 3 < pc.K;
    vec4 v = vec4(0.0);
    if (QUADS_A != 0 && whole) {
      v = QUAD(a, a_index(base_a, m, k, pc.lda) / 4);
    } else {
      for (uint s = 0; s < step; ++s) {
        const uint ms = TRANS_A != 0 ? m + s : m, ks = TRANS_A != 0 ? k : k + s;
        if (ms < pc.M && ks < pc.K) v[s] = ELEMENT(a, a_index(base_a, ms, ks, pc.lda));
      }
    }
    for (uint s = 0; s < step; ++s)
      a_tile[TRANS_A != 0 ? (mm + s) * A_STRIDE + kk : mm * A_STRIDE + kk + s] = staged(v[s]);
  }
}

// The K tile from k0 of op(B), affine-mapped, into b_tile, as stage_a (along n, or along k when
// transposed; QUADS_B).
void stage_b(uint base_b, uint n0, uint k0) {
  const uint run = TRANS_B != 0 ? BK : BN;
  const uint step = QUADS_B != 0 ? 4 : 1;
  for (uint e = gl_LocalInvocationIndex; e < BK * BN / step; e += INVOCATIONS) {
    const uint along = (e % (run / step)) * step, across = e / (run / step);
    const uint nn = TRANS_B != 0 ? across : along, kk = TRANS_B != 0 ? along : across;
    const uint n = n0 + nn, k = k0 + kk;
    const bool whole = TRANS_B != 0 ? n < pc.N && k + 3 < pc.K : k < pc.K && n + 3 < pc.N;
    vec4 v = vec4(0.0);
    if (QUADS_B != 0 && whole) {
      v = QUAD(b, b_index(base_b, k, n, pc.ldb) / 4);
    } else {
      for (uint s = 0; s < step; ++s) {
        const uint ks = TRANS_B != 0 ? k + s : k, ns = TRANS_B != 0 ? n : n + s;
        if (ks < pc.K && ns < pc.N) v[s] = ELEMENT(b, b_index(base_b, ks, ns, pc.ldb));
      }
    }
    for (uint s = 0; s < step; ++s) {
      const uint ks = TRANS_B != 0 ? k + s : k, ns = TRANS_B != 0 ? n : n + s;
      const bool inside = ks < pc.K && ns < pc.N;  // outside: 0, whatever the affine map
      b_tile[(kk + (TRANS_B != 0 ? s : 0)) * B_STRIDE + nn + (TRANS_B != 0 ? 0 : s)] =
          staged(inside ? affine_relu(ks, ns, v[s]) : 0.0);
    }
  }
}

// The first row of this owner's fragment i and column of its fragment j, inside the workgroup tile.
uint fragment_row(uint i) { return ((OWNER / WARPS_N) * FM + i) * LM; }
uint fragment_col(uint j) { return ((OWNER % WARPS_N) * FN + j) * LN; }

#ifdef NV_FRAGMENTS
void clear_accumulators() {
  for (uint i = 0; i < FM; ++i)
    for (uint j = 0; j < FN; ++j) acc[i][j] = ACCUMULATOR(0.0);
}

// acc += the staged tile's product, one fragment step of LK at a time.
void multiply_staged() {
  for (uint s = 0; s < KSTEPS; ++s) {
    A_FRAGMENT fa[FM];
    for (uint i = 0; i < FM; ++i)
      coopMatLoadNV(fa[i], a_tile, fragment_row(i) * A_STRIDE + s * LK, A_STRIDE, false);
    for (uint j = 0; j < FN; ++j) {
      B_FRAGMENT fb;
      coopMatLoadNV(fb, b_tile, s * LK * B_STRIDE + fragment_col(j), B_STRIDE, false);
      for (uint i = 0; i < FM; ++i) acc[i][j] = coopMatMulAddNV(fa[i], fb, acc[i][j]);
    }
  }
}

void store_accumulators() {
  for (uint i = 0; i < FM; ++i)
    for (uint j = 0; j < FN; ++j)
      coopMatStoreNV(acc[i][j], c_tile, fragment_row(i) * C_STRIDE + fragment_col(j), C_STRIDE,
                     false);
}
#else
uint lane() { return gl_LocalInvocationIndex % LANES; }

void clear_accumulators() {
  for (uint i = 0; i < FM; ++i)
    for (uint j = 0; j < FN; ++j)
      for (uint t = 0; t < LM * LN / LANES; ++t) acc[i][j][t] = 0.0;
}

void multiply_staged() {
  for (uint s = 0; s < KSTEPS; ++s)
    for (uint i = 0; i < FM; ++i)
      for (uint j = 0; j < FN; ++j)
        for (uint t = 0; t < LM * LN / LANES; ++t) {
          const uint r = fragment_row(i) + (lane() + t * LANES) / LN;
          const uint col = fragment_col(j) + (lane() + t * LANES) % LN;
          float sum = acc[i][j][t];
          for (uint kk = s * LK; kk < (s + 1) * LK; ++kk)
            sum = fma(a_tile[r * A_STRIDE + kk], b_tile[kk * B_STRIDE + col], sum);
          acc[i][j][t] = sum;
        }
}

void store_accumulators() {
  for (uint i = 0; i < FM; ++i)
    for (uint j = 0; j < FN; ++j)
      for (uint t = 0; t < LM * LN / LANES; ++t) {
        const uint r = fragment_row(i) + (lane() + t * LANES) / LN;
        const uint col = fragment_col(j) + (lane() + t * LANES) % LN;
        c_tile[r * C_STRIDE + col] = acc[i][j][t];
      }
}
#endif

// The workgroup's tile of C: (value + beta·C + bias) (+ addend), as matmul.comp's plain result.
void store(uint base_c, uint m0, uint n0) {
  for (uint e = gl_LocalInvocationIndex; e < BM * BN; e += INVOCATIONS) {
    const uint m = m0 + e / BN, n = n0 + e % BN;
    if (m >= pc.M || n >= pc.N) continue;
    const uint at = base_c + m * pc.ldc + n;
    float value = c_tile[(e / BN) * C_STRIDE + e % BN];
    if (pc.beta != 0.0) value = fma(pc.beta, float(c[at]), value);
    value += bias[pc.offset_bias + m];
#ifdef ADDEND
    value += ELEMENT(addend, at);
#endif
    c[at] = float16_t(value);
  }
}

void main() {
  const uint m0 = gl_WorkGroupID.y * BM, n0 = gl_WorkGroupID.x * BN;
  const uint batch = gl_WorkGroupID.z;
  const uint base_a = pc.offset_a + batch * pc.stride_a;
  const uint base_b = pc.offset_b + batch * pc.stride_b;
  clear_accumulators();
  for (uint k0 = 0; k0 < pc.K; k0 += BK) {
    barrier();  // every fragment of the previous tile is loaded
    stage_a(base_a, m0, k0);
    stage_b(base_b, n0, k0);
    barrier();
    multiply_staged();
  }
  store_accumulators();
  barrier();
  store(pc.offset_c + batch * pc.stride_c, m0, n0);
}
