#include "runtime/matmul.h"

#include <algorithm>
#include <array>
#include <vector>

#include "runtime/errors.h"
#include "runtime/matmul_cooperative.h"
#include "runtime_kernels.h"

namespace oanet::rt {
namespace {

// The shared arrays of shaders/runtime/matmul.comp (tile rows padded by one float; one float each
// when unused). |split_b|: the divided variant stages B's low half too.
std::uint64_t shared_bytes(const MatmulConfig& c, bool split_b = false) {
  const std::uint64_t a_tile = std::uint64_t{c.bk} * (c.wg_y * c.tm + 1) + 1;
  const std::uint64_t b_tile = std::uint64_t{c.bk} * (c.wg_x * c.tn + 1) + 1;
  return 4 * (a_tile + b_tile * (split_b ? 2 : 1));
}

// Highest element index + 1 that a row-major stored operand touches, per batch entry.
std::uint64_t extent(std::uint64_t rows, std::uint64_t cols, std::uint64_t ld) {
  return (rows - 1) * ld + cols;
}

void check_fits(const char* name, std::uint64_t offset, std::uint64_t stride, std::uint32_t batch,
                std::uint64_t per_entry, const BufferRange& range) {
  const std::uint64_t needed = offset + std::uint64_t{batch - 1} * stride + per_entry;
  OANET_CHECK(needed <= range.count(), "matmul: operand ", name, " needs ", needed, " ",
              element_name(range.element), " elements but its range holds ", range.count());
}

// The subgroup operations of the matmul*_subgroup modules.
constexpr std::uint32_t kSharingOperations =
    VK_SUBGROUP_FEATURE_BALLOT_BIT | VK_SUBGROUP_FEATURE_VOTE_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_BIT;

// The subgroup size across which the register-blocked family shares A on |d|, 0 where it cannot:
// the operations, subgroups of 4 to 16 lanes (a chunk of that many k is held per lane, read in
// quads) and workgroup rows of whole subgroups.
std::uint32_t sharing_subgroup(const MatmulConfig& c, const DeviceInfo& d) {
  const std::uint32_t s = d.subgroup_size;
  const bool operations =
      (d.compute_subgroup_operations & kSharingOperations) == kSharingOperations;
  return c.bk == 0 && operations && s >= 4 && s <= 16 && s % 4 == 0 && c.wg_x % s == 0 ? s : 0;
}

// Whether a stored operand may be read as aligned quads along its rows.
bool quad_aligned(std::uint32_t ld, std::uint32_t offset, std::uint32_t stride,
                  const BufferRange& range) {
  return ld % 4 == 0 && offset % 4 == 0 && stride % 4 == 0 && range.offset % 16 == 0;
}

// Specialization constants 3... of shaders/runtime/matmul.comp: tiles, transposes, which operands
// are read as quads (every quad aligned and inside a row; see the shader), the sharing subgroup.
std::vector<std::uint32_t> matmul_constants(const MatmulOp& op, const MatmulPush& p,
                                            const MatmulConfig& c, std::uint32_t subgroup,
                                            const BufferRange& a, const BufferRange& b,
                                            const BufferRange& out) {
  const bool registers = c.bk == 0;
  const bool a_aligned = quad_aligned(p.lda, p.offset_a, p.stride_a, a);
  const bool b_aligned = quad_aligned(p.ldb, p.offset_b, p.stride_b, b) &&
                         (!op.pair.lo || op.pair.lo->offset % 16 == 0);
  // Register-blocked: quads of A and of a transposed B only in the subgroup's chunks of K.
  const bool quads_a =
      a_aligned && (registers ? subgroup > 0 && c.tm % 4 == 0 && (!op.transpose_a || op.m % 4 == 0)
                              : (op.transpose_a ? c.wg_y * c.tm : c.bk) % 4 == 0);
  const bool quads_b =
      b_aligned && (registers ? (op.transpose_b ? subgroup > 0 : op.n % 4 == 0 && c.tn % 4 == 0)
                              : (op.transpose_b ? c.bk : c.wg_x * c.tn) % 4 == 0);
  const bool quads_c = registers && quads_b && !op.transpose_b && !op.compensated &&
                       !op.pair.divisor && quad_aligned(p.ldc, p.offset_c, p.stride_c, out) &&
                       (!op.epilogue.addend || op.epilogue.addend->offset % 16 == 0);
  return {c.tm, c.tn, op.transpose_a, op.transpose_b, c.bk, quads_a, quads_b, quads_c, subgroup};
}

// The module of |op|'s variant of shaders/runtime/matmul.comp (shaders/variants.txt), or of its
// subgroup-sharing, texel or float16-C twins.
const ShaderModule& matmul_module(const MatmulOp& op, bool subgroup, bool texels, bool half_c) {
  const Features features = matmul_features(op)
                                .with(Feature::float16, half_c)
                                .with(Feature::subgroup, subgroup)
                                .with(Feature::texel, texels);
  OANET_CHECK(!half_c || shaders::find_module(shaders::runtime::matmul, features),
              "matmul: a float16 C is written by the plain accumulation of a bias (with the "
              "prologue, and the addend) or of a pair only");
  return shader_module(shaders::runtime::matmul, features);
}

}  // namespace

Features matmul_features(const MatmulOp& op) {
  return Features{}
      .with(Feature::bias, op.epilogue.bias != nullptr)
      .with(Feature::affine_relu, op.prologue.affine_relu != nullptr)
      .with(Feature::addend, op.epilogue.addend != nullptr)
      .with(Feature::compensated, op.compensated)
      .with(Feature::pair, op.pair.divisor && op.pair.lo)
      .with(Feature::divisor, op.pair.divisor && !op.pair.lo);
}

const char* cooperative_name(Cooperative kind) {
  switch (kind) {
    case Cooperative::kNvidia:
      return "nvidia";
    case Cooperative::kEmulated:
      return "emulated";
    default:
      return "none";
  }
}

std::string MatmulConfig::describe() const {
  return detail::concat(
      bk == 0 ? "register-blocked" : "shared-memory tiled", ", workgroup ", wg_x, "x", wg_y, ", ",
      tm, "x", tn, " outputs per invocation", bk == 0 ? "" : detail::concat(", K tile ", bk),
      texels ? ", texel operands" : "",
      cooperative == Cooperative::kNone
          ? ""
          : detail::concat(", float16 products on ", cooperative_name(cooperative),
                           " cooperative-matrix fragments"));
}

void check_matmul_config(const MatmulConfig& c, const DeviceInfo& d) {
  OANET_CHECK(c.wg_x >= 1 && c.wg_y >= 1 && c.tm >= 1 && c.tn >= 1, "matmul config ", c.describe(),
              ": every size must be at least 1");
  // Each side first, so that the products below cannot wrap.
  OANET_CHECK(c.wg_x <= d.max_workgroup_size[0] && c.wg_y <= d.max_workgroup_size[1] &&
                  c.wg_x * c.wg_y <= d.max_workgroup_invocations,
              "matmul config ", c.describe(), " exceeds the workgroup limits of ", d.name);
  OANET_CHECK(c.tm <= kMaxTileSide && c.tn <= kMaxTileSide && c.tm * c.tn <= kMaxTileOutputs,
              "matmul config ", c.describe(), ": the kernel holds at most ", kMaxTileSide,
              " outputs per side and ", kMaxTileOutputs, " in all per invocation");
  OANET_CHECK(shared_bytes(c) <= d.max_shared_memory_bytes, "matmul config ", c.describe(),
              " needs ", shared_bytes(c), " bytes of shared memory; ", d.name, " has ",
              d.max_shared_memory_bytes);
  if (c.cooperative != Cooperative::kNone) check_cooperative(c.cooperative, d);
}

namespace {

// Shrinks |c| to the device: halve the workgroup, then the K tile, until it fits.
MatmulConfig fitted(MatmulConfig c, const DeviceInfo& d) {
  while (c.wg_x * c.wg_y > d.max_workgroup_invocations && c.wg_y > 1) c.wg_y /= 2;
  while (c.wg_x * c.wg_y > d.max_workgroup_invocations && c.wg_x > 1) c.wg_x /= 2;
  while (shared_bytes(c) > d.max_shared_memory_bytes && c.bk > 1) c.bk /= 2;
  check_matmul_config(c, d);
  return c;
}

// The capped tile of compensated and chunked accumulation: about 17 flops per term make the first
// compute-bound, B's low half doubles the loads of both, and a larger register tile only lengthens
// the pipeline compile (32x16 outputs: one to two minutes on lavapipe, once per specialization;
// the chunked one gained under 10% from 16x8 or 16x16, docs/performance-history.md). The chunked
// one (the pair variant) runs 8x4: in A/B runs on lavapipe (2026-12-22) it took
// 38 ms of a B 1 eval forward against 42 at 8x8 and 46–51 at 16x8 (per-output arithmetic, and so
// every result, is the same whatever the tile). The chunked product of a float B (matmul_divisor,
// no low half) runs 16x8: its GPU time in a B 8 eval forward was 87–94 ms against 88–93 at 8x8 and
// 93–99 at 8x4 (2026-12-25, docs/performance-history.md).
MatmulConfig for_accumulation(MatmulConfig c, const MatmulOp& op) {
  if ((op.compensated || op.pair.divisor) && c.bk == 0) {
    const bool float_b = op.pair.divisor && !op.pair.lo;
    c.tm = std::min(c.tm, float_b ? 16u : 8u);
    c.tn = std::min(c.tn, op.compensated || float_b ? 8u : 4u);
  }
  return c;
}

}  // namespace

MatmulConfig register_blocked_config(const DeviceInfo& d) {
  const std::uint32_t lanes = d.subgroup_size >= 8 && d.subgroup_size <= 16 ? d.subgroup_size : 8;
  if (d.max_texel_buffer_elements > 0) return fitted({lanes, 1, 16, 8, 0, true}, d);
  return fitted({lanes, 1, 32, 16, 0}, d);
}

MatmulConfig shared_tiled_config(const DeviceInfo& d) {
  MatmulConfig c{16, 16, 4, 4, 32};
  while (c.bk > 8 && 2 * shared_bytes(c, true) > d.max_shared_memory_bytes) c.bk /= 2;
  return fitted(c, d);
}

MatmulConfig matmul_config_for(const DeviceInfo& d) {
  return d.type == VK_PHYSICAL_DEVICE_TYPE_CPU ? register_blocked_config(d) : shared_tiled_config(d);
}

MatmulOp matmul_op(std::uint32_t m, std::uint32_t k, std::uint32_t n, bool transpose_a,
                   bool transpose_b) {
  MatmulOp op;
  op.m = m;
  op.k = k;
  op.n = n;
  op.transpose_a = transpose_a;
  op.transpose_b = transpose_b;
  return op;
}

double matmul_flops(const MatmulOp& op) {
  return 2.0 * op.m * op.n * double(op.k) * op.batch;
}

void record_matmul(Graph& graph, const MatmulOp& op, BufferRange a, BufferRange b, BufferRange c,
                   const MatmulConfig* config) {
  const BufferRange* bias = op.epilogue.bias;
  const BufferRange* addend = op.epilogue.addend;
  const BufferRange* affine = op.prologue.affine_relu;
  OANET_CHECK(op.m > 0 && op.n > 0 && op.k > 0 && op.batch > 0, "matmul: M=", op.m, " N=", op.n,
              " K=", op.k, " batch=", op.batch, " must all be positive");
  const std::uint32_t lda = op.lda ? op.lda : (op.transpose_a ? op.m : op.k);
  const std::uint32_t ldb = op.ldb ? op.ldb : (op.transpose_b ? op.k : op.n);
  const std::uint32_t ldc = op.ldc ? op.ldc : op.n;
  const std::uint32_t stride_c = op.batch_stride_c ? op.batch_stride_c : op.m * ldc;
  const std::uint64_t a_rows = op.transpose_a ? op.k : op.m, a_cols = op.transpose_a ? op.m : op.k;
  const std::uint64_t b_rows = op.transpose_b ? op.n : op.k, b_cols = op.transpose_b ? op.k : op.n;
  OANET_CHECK(lda >= a_cols && ldb >= b_cols && ldc >= op.n, "matmul: leading dimensions lda=", lda,
              " ldb=", ldb, " ldc=", ldc, " are shorter than the stored rows");
  check_fits("A", op.offset_a, op.batch_stride_a, op.batch, extent(a_rows, a_cols, lda), a);
  check_fits("B", op.offset_b, op.batch_stride_b, op.batch, extent(b_rows, b_cols, ldb), b);
  check_fits("C", op.offset_c, stride_c, op.batch, extent(op.m, op.n, ldc), c);
  if (bias) check_fits("bias", op.offset_bias, 0, 1, op.m, *bias);

  const MatmulConfig cfg =
      for_accumulation(config ? *config : matmul_config_for(graph.context().device()), op);
  check_matmul_config(cfg, graph.context().device());
  const MatmulPush push{op.m,       op.n,       op.k,        lda,         ldb,
                        ldc,        op.batch_stride_a, op.batch_stride_b, stride_c,
                        op.offset_a, op.offset_b, op.offset_c, op.offset_bias, op.beta};
  OANET_CHECK((!op.pair.lo || op.pair.divisor) && (!op.pair.divisor || !bias) &&
                  (op.pair.lo || !op.pair.divisor || !op.compensated),
              "matmul: B's low half comes with a divisor, a divisor with no bias, and a divisor "
              "of a float B with chunked (not compensated) sums");
  if (op.pair.divisor)
    check_fits("column divisor", 0, 2 * op.n, op.batch, 2 * op.n, *op.pair.divisor);
  if (op.pair.lo) {
    check_fits("B low half", op.offset_b, op.batch_stride_b, op.batch, extent(b_rows, b_cols, ldb),
               *op.pair.lo);
    OANET_CHECK(shared_bytes(cfg, true) <= graph.context().device().max_shared_memory_bytes,
                "matmul config ", cfg.describe(), " with a split B needs ", shared_bytes(cfg, true),
                " bytes of shared memory; ", graph.context().device().name, " has ",
                graph.context().device().max_shared_memory_bytes);
  }
  if (affine) {
    OANET_CHECK(!op.compensated && !op.pair.divisor,
                "matmul: the affine-ReLU prologue comes with plain accumulation");
    check_fits("B affine", 0, 0, 1, 2ull * op.batch * (op.transpose_b ? op.n : op.k), *affine);
  }
  if (addend) {
    OANET_CHECK(affine && bias && op.beta == 0.0f,
                "matmul: an addend comes with the affine-ReLU prologue, a bias and beta = 0");
    check_fits("addend", op.offset_c, stride_c, op.batch, extent(op.m, op.n, ldc), *addend);
  }
  const DeviceInfo& device = graph.context().device();
  // Float16 operands and a float16 C need the texel twins (RGBA16F views; only C is a storage
  // buffer, of float16); float32 ones take them where the configuration says.
  std::vector<const BufferRange*> operands = {&a, &b, op.pair.lo, addend};
  std::erase(operands, nullptr);
  const bool half_c = c.element == Element::kFloat16;
  const bool needs_texels = half_c || std::any_of(operands.begin(), operands.end(), [](auto* r) {
                              return r->element == Element::kFloat16;
                            });
  const bool bindable = std::all_of(operands.begin(), operands.end(),
                                    [&](auto* r) { return texel_bindable(*r, device); });
  const bool texels = (cfg.texels || needs_texels) && bindable;
  OANET_CHECK(texels || !needs_texels, "matmul: ", device.name,
              " cannot bind this product's float16 operands as RGBA16F texel buffers (format, "
              "alignment or maxTexelBufferElements); it takes float32 operands there");
  std::vector<Binding> bindings = {reads(a), reads(b),
                                   op.beta != 0.0f ? read_writes(c) : writes(c)};
  if (bias) bindings.push_back(reads(*bias));
  if (affine) bindings.push_back(reads(*affine));
  if (addend) bindings.push_back(reads(*addend));
  if (op.pair.divisor) bindings.push_back(reads(*op.pair.divisor));
  if (op.pair.lo) bindings.push_back(reads(*op.pair.lo));
  if (cfg.cooperative != Cooperative::kNone && bindable &&
      cooperative_serves(op, b.element, c.element)) {
    const OperandQuads quads{quad_aligned(lda, op.offset_a, op.batch_stride_a, a),
                             quad_aligned(ldb, op.offset_b, op.batch_stride_b, b)};
    record_cooperative_matmul(graph, op, push, cfg.cooperative, quads, std::move(bindings));
    return;
  }
  const std::uint32_t subgroup = sharing_subgroup(cfg, device);
  const KernelSpec kernel(matmul_module(op, subgroup > 0, texels, half_c),
                          {cfg.wg_x, cfg.wg_y, 1},
                          matmul_constants(op, push, cfg, subgroup, a, b, c));
  const std::uint32_t n_groups = groups_for(op.n, cfg.wg_x * cfg.tn);
  const std::uint32_t m_groups = groups_for(op.m, cfg.wg_y * cfg.tm);
  const Groups groups =
      cfg.bk == 0 ? Groups{m_groups, n_groups, op.batch} : Groups{n_groups, m_groups, op.batch};
  graph.dispatch(kernel, std::move(bindings), push, groups);
}

}  // namespace oanet::rt
