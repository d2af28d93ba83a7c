// Recording the batched matmul kernel (shaders/runtime/matmul.comp; its variants in
// shaders/variants.txt):
//   C[b] = op(A[b]) · op(prologue(B[b])) + beta · C[b]  (+ bias[m] + addend[b]),   b < batch
// with op(A) M×K, op(B) K×N, C M×N, row-major, float32 accumulation. Operands and C are float32,
// or float16 where their range says so (rt::Element): float16 operands are read through RGBA16F
// texel views, and a float16 C (the variants that have one) is rounded once.
// A batch of products with a shared left factor is one call: A = W (batch_stride_a = 0), B and C
// per entry; their gradients: dB = Wᵀ·dC (transpose_a), dW_b = dC_b·B_bᵀ (transpose_b; then
// sum over b).
#pragma once
#include <cstdint>
#include <string>

#include "runtime/device_info.h"
#include "runtime/graph.h"

namespace oanet::rt {

// The operand map of B applied as it is loaded (plain accumulation): B is read as
// relu(scale·B + shift), the scale and shift per (batch entry b, stored row of B: row k of op(B),
// or column n with transpose_b), 2 × batch × K (or N) floats, the scales then the shifts.
struct MatmulPrologue {
  const BufferRange* affine_relu = nullptr;
};

// What is added to the accumulated product before C is written: bias[m] (M floats from
// MatmulOp::offset_bias), then an addend R laid out like C (the same offsets and strides, in its own
// range; with a bias, the prologue and beta = 0, the variant shaders/variants.txt builds).
struct MatmulEpilogue {
  const BufferRange* bias = nullptr;
  const BufferRange* addend = nullptr;
};

// A ratio (no bias): batch × N float pairs d (hi, lo) dividing column n of entry b after the
// accumulation, C = op(A)·op(B + lo) / d, rounded once, with B given as an unevaluated pair
// B + lo (lo laid out like B), or as a float where lo is null: for operands whose normalizer is
// applied after the product. With MatmulOp::compensated (and a pair) every term is compensated;
// without, terms are summed by fma in chunks of at most a subgroup's size and the chunks by
// TwoSum (about 3 flops per term; the float B takes half the terms).
struct MatmulPair {
  const BufferRange* lo = nullptr;
  const BufferRange* divisor = nullptr;
};

struct MatmulOp {
  std::uint32_t m = 0, n = 0, k = 0;
  std::uint32_t batch = 1;
  bool transpose_a = false;  // A is stored K×M
  bool transpose_b = false;  // B is stored N×K
  // Elements between consecutive stored rows; 0 means packed (the stored row length).
  std::uint32_t lda = 0, ldb = 0, ldc = 0;
  // Elements between batch entries. 0 for A or B means the same matrix for every b (shared
  // weights); 0 for C means packed (M·ldc), since batch entries must not share outputs.
  std::uint32_t batch_stride_a = 0, batch_stride_b = 0, batch_stride_c = 0;
  // Element offsets of batch entry 0 inside the bound ranges (no alignment requirement).
  std::uint32_t offset_a = 0, offset_b = 0, offset_c = 0, offset_bias = 0;
  // C is read (and declared read-write) only when beta != 0.
  float beta = 0.0f;
  // Compensated float32 accumulation (about 17 flops per term, the bias and beta·C inside the sum,
  // rounded once: close to a double dot product), for results whose rounding later computations
  // amplify.
  bool compensated = false;
  MatmulPrologue prologue;
  MatmulEpilogue epilogue;
  MatmulPair pair;
};

// An M×K·K×N product (packed operands, batch 1) with the given transposes: the shape of a product
// for tuning, benchmarks and tests.
MatmulOp matmul_op(std::uint32_t m, std::uint32_t k, std::uint32_t n, bool transpose_a = false,
                   bool transpose_b = false);

// Where a configuration sends the products the cooperative-matrix kernel serves
// (runtime/matmul_cooperative.h: float16 B and C with a bias); every other product takes the
// configuration's tiles.
enum class Cooperative : std::uint8_t {
  kNone,      // the tiles
  kNvidia,    // VK_NV_cooperative_matrix fragments (DeviceInfo::cooperative_matrix)
  kEmulated,  // the same kernel with its fragment operations in plain GLSL, on any device: for
              // testing its tiling where there is no extension (slow; never tuned in; its modules
              // are built into the test binaries only)
};
const char* cooperative_name(Cooperative kind);  // "none", "nvidia", "emulated"

// The tile configuration; see shaders/runtime/matmul.comp. bk = 0 is register-blocked: where the
// device has subgroup ballot, vote and shuffle and wg_x is a multiple of its subgroup size (4 to
// 16), A is shared across each subgroup (the subgroup variants); compensated accumulation caps its
// tile at 8x8 per invocation, the chunked pair variant at 8x4 and the chunked product of a float B
// at 16x8 (compute- or load-bound, and larger tiles only lengthen the compile; measured,
// runtime/matmul.cpp).
// Operands are read as quads wherever their alignment allows; record_matmul decides per op.
struct MatmulConfig {
  std::uint32_t wg_x = 16, wg_y = 8;  // invocations per workgroup
  std::uint32_t tm = 4, tn = 4;       // outputs per invocation
  std::uint32_t bk = 0;               // K depth of the shared-memory tiles, 0 = none
  // A and B (and B's low half, the addend) read through uniform texel buffers of quads (the
  // texel variants) wherever the device can bind them so; else, and for C, storage buffers.
  // On CPU devices a texel fetch is a vector gather and a storage-buffer load in a loop a loop over
  // the lanes (docs/PERFORMANCE.md).
  bool texels = false;
  Cooperative cooperative = Cooperative::kNone;
  std::string describe() const;       // "register-blocked, workgroup 8x1, 32x16 outputs per invocation"
  bool operator==(const MatmulConfig&) const = default;
};

// The configuration for |device| without measuring (runtime/matmul_tuner.h measures):
// register-blocked on CPU devices (lavapipe, where shared-memory barriers are expensive and every
// buffer load in a loop is a per-lane loop; docs/PERFORMANCE.md), shared-memory tiles on GPUs.
// Both are shrunk to the device's workgroup and shared-memory limits.
MatmulConfig matmul_config_for(const DeviceInfo& device);
// The two families, each fitted to |device|.
// One row of 8 lanes (or of one subgroup of 8 to 16): 16x8 outputs each with texel operands where
// the device has them, else 32x16 (fewer, costlier loads): lavapipe's best of each.
MatmulConfig register_blocked_config(const DeviceInfo& device);
// 16x16 invocations, 4x4 outputs each, and the deepest K tile of 32, 16 or 8 whose tiles (all three
// of the pair variant) take at most half the shared memory. Unmeasured: no GPU here yet.
MatmulConfig shared_tiled_config(const DeviceInfo& device);
// The register tile of one invocation (tm x tn accumulators, fully unrolled): the largest
// candidate is 32x16, and a larger one only grows the pipeline compile (tm = tn = 4096 ran for
// minutes on lavapipe) or the registers it spills.
inline constexpr std::uint32_t kMaxTileSide = 32, kMaxTileOutputs = 32 * 16;
// Throws unless |config| fits |device| (invocations, workgroup size, shared memory; the cooperative
// kernel's too, and the extension where it needs it) and the kernel (kMaxTileSide,
// kMaxTileOutputs).
void check_matmul_config(const MatmulConfig& config, const DeviceInfo& device);

// The features of |op|'s variant (shaders/variants.txt): its epilogue, prologue, pair and
// accumulation; record_matmul adds those of its operands' elements and bindings.
Features matmul_features(const MatmulOp& op);

// The push-constant block of shaders/runtime/matmul.comp, in its declaration order.
struct MatmulPush {
  std::uint32_t m, n, k;
  std::uint32_t lda, ldb, ldc;
  std::uint32_t stride_a, stride_b, stride_c;
  std::uint32_t offset_a, offset_b, offset_c, offset_bias;
  float beta;
};

// Records |op| into |graph|: the module of its variant (shaders/variants.txt: its prologue,
// epilogue, pair and accumulation, and the operands' elements and bindings). Checks that every
// operand fits its range. |config| defaults to matmul_config_for(the graph's device).
void record_matmul(Graph& graph, const MatmulOp& op, BufferRange a, BufferRange b, BufferRange c,
                   const MatmulConfig* config = nullptr);

// 2·M·N·K·batch.
double matmul_flops(const MatmulOp& op);

}  // namespace oanet::rt
