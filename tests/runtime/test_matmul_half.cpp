// The matmul with float16 maps (--precision half): float16 operands read through RGBA16F texel
// views and a float16 C written by the matmul*_half modules, on every tile family (the storage
// configurations included: a float16 map forces the texel twin), shapes no tile divides, batches,
// offsets and strides, against a double product of the same (float16) inputs.
//
// Tolerance, per element: |out − ref| ≤ 2⁻¹⁰·|ref| + 1e-5·max|ref|. The first term is the one
// rounding of C to float16 (2⁻¹¹ relative when rounded to nearest; 2⁻¹⁰ allows a device that
// rounds toward zero, which Vulkan permits), the second the float32 accumulation as in
// test_matmul.cpp. Reading float16 bits as float32, a wrong element offset or a lost conversion
// errs by orders of magnitude more.
// The cooperative-matrix kernel (runtime/matmul_cooperative.h) rounds A and the mapped B to float16
// as well: its reference rounds them likewise (to nearest), and its tolerance adds 2⁻¹⁰·(|A|·|B|)
// per element, one float16 step of either operand where the device rounds the other way. The
// emulated kernel runs everywhere; the VK_NV one where the device has it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "base/error.h"
#include "host/core/float16.h"
#include "runtime/graph.h"
#include "runtime/matmul.h"
#include "runtime/matmul_cooperative.h"
#include "tests/runtime/matmul_test_cases.h"
#include "tests/support/compare.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

using rt::Element;
using rt::matmul_op;

// A device array of float32 or float16 elements with the host's copy of its values (already
// rounded to float16 where it is float16).
struct Array {
  rt::Buffer buffer;
  Element element = Element::kFloat32;
  std::vector<double> values;

  rt::BufferRange range() const { return rt::element_range(buffer, element, 0, values.size()); }
  std::vector<double> download(rt::Context& ctx) const {
    std::vector<double> out(values.size());
    if (element == Element::kFloat32) {
      const auto v = ctx.download<float>(buffer);
      std::copy_n(v.begin(), out.size(), out.begin());
    } else {
      std::vector<std::uint16_t> v(values.size());
      ctx.download(buffer, v.data(), v.size() * 2);
      for (std::size_t i = 0; i < v.size(); ++i) out[i] = float16_to_float(v[i]);
    }
    return out;
  }
};

Array make_array(rt::Context& ctx, std::size_t n, Element element, std::uint32_t seed) {
  Array a;
  a.element = element;
  const auto v = random_vector<float>(n, seed);
  a.buffer = ctx.allocate((n * rt::element_bytes(element) + 15) / 16 * 16);
  if (element == Element::kFloat32) {
    ctx.upload(a.buffer, v);
    a.values.assign(v.begin(), v.end());
  } else {
    std::vector<std::uint16_t> bits(n);
    for (std::size_t i = 0; i < n; ++i) {
      bits[i] = float_to_float16(v[i]);
      a.values.push_back(float16_to_float(bits[i]));
    }
    ctx.upload(a.buffer, bits.data(), n * 2);
  }
  return a;
}

struct HalfCase {
  rt::MatmulOp op;
  Element a = Element::kFloat32, b = Element::kFloat16, c = Element::kFloat16;
  bool bias = true, affine = false, addend = false;
  bool divided = false;  // the pooling product: B + B_lo, column n divided by a float pair
};

void check_half_case(rt::Context& ctx, const HalfCase& hc, const rt::MatmulConfig* config,
                     std::uint32_t seed) {
  const rt::MatmulOp& op = hc.op;
  const std::size_t a_rows = op.transpose_a ? op.k : op.m, a_cols = op.transpose_a ? op.m : op.k;
  const std::size_t b_rows = op.transpose_b ? op.n : op.k, b_cols = op.transpose_b ? op.k : op.n;
  const std::size_t lda = op.lda ? op.lda : a_cols, ldb = op.ldb ? op.ldb : b_cols;
  const std::size_t ldc = op.ldc ? op.ldc : op.n;
  const std::size_t stride_c = op.batch_stride_c ? op.batch_stride_c : op.m * ldc;
  const std::size_t c_size = op.offset_c + (op.batch - 1) * stride_c + op.m * ldc;
  const Array a =
      make_array(ctx, op.offset_a + (op.batch - 1) * op.batch_stride_a + a_rows * lda, hc.a, seed);
  const Array b = make_array(ctx, op.offset_b + (op.batch - 1) * op.batch_stride_b + b_rows * ldb,
                             hc.b, seed + 1);
  const Array c = make_array(ctx, c_size, hc.c, seed + 2);
  const Array bias = make_array(ctx, op.m, Element::kFloat32, seed + 3);
  const std::size_t affine_rows = std::size_t(op.batch) * (op.transpose_b ? op.n : op.k);
  const Array affine = make_array(ctx, 2 * affine_rows, Element::kFloat32, seed + 4);
  const Array addend = make_array(ctx, c_size, hc.c, seed + 5);
  Array b_lo = make_array(ctx, b.values.size(), Element::kFloat32, seed + 6);
  Array divisor = make_array(ctx, 2 * std::size_t(op.batch) * op.n, Element::kFloat32, seed + 7);
  for (std::size_t i = 0; i < divisor.values.size(); ++i)  // hi in [1.5, 2.5), lo ~1e-8 of it
    divisor.values[i] = i % 2 ? 1e-8 * divisor.values[i] : 2.0 + 0.5 * divisor.values[i];
  for (double& v : b_lo.values) v *= 1e-8;
  const std::vector<float> lo(b_lo.values.begin(), b_lo.values.end()),
      d(divisor.values.begin(), divisor.values.end());
  ctx.upload(b_lo.buffer, lo);
  ctx.upload(divisor.buffer, d);
  const rt::BufferRange bias_range = bias.range(), affine_range = affine.range(),
                        addend_range = addend.range(), b_lo_range = b_lo.range(),
                        divisor_range = divisor.range();
  rt::MatmulOp recorded = op;
  if (hc.affine) recorded.prologue.affine_relu = &affine_range;
  if (hc.addend) recorded.epilogue.addend = &addend_range;
  if (hc.bias) recorded.epilogue.bias = &bias_range;
  if (hc.divided) recorded.pair = {&b_lo_range, &divisor_range};
  // The cooperative kernel takes the product where the configuration names one and it serves it
  // (the dispatch's label, where the device has timestamps, says which ran).
  const bool cooperative = config && config->cooperative != rt::Cooperative::kNone &&
                           rt::cooperative_serves(recorded, hc.b, hc.c);
  rt::GraphOptions options;
  options.profile = ctx.device().timestamp_period_ns > 0.0f;
  rt::Graph g(ctx, options);
  rt::record_matmul(g, recorded, a.range(), b.range(), c.range(), config);
  g.run();
  const std::vector<double> out = c.download(ctx);
  if (g.profiling()) {
    EXPECT_EQ(g.timings().at(0).label.find("_cooperative") != std::string::npos, cooperative)
        << g.timings().at(0).label;
  }

  std::vector<double> expected = c.values;  // untouched padding stays as it was
  std::vector<double> staged_rounding(expected.size(), 0.0);  // the cooperative kernel's operands
  for (std::uint32_t e = 0; e < op.batch; ++e) {
    RowMatrix A = stored(a.values, op.offset_a + e * op.batch_stride_a, a_rows, a_cols, lda);
    RowMatrix B = stored(b.values, op.offset_b + e * op.batch_stride_b, b_rows, b_cols, ldb);
    if (hc.divided)
      B += stored(b_lo.values, op.offset_b + e * op.batch_stride_b, b_rows, b_cols, ldb);
    if (op.transpose_a) A.transposeInPlace();
    if (op.transpose_b) B.transposeInPlace();
    if (hc.affine)
      for (std::size_t k = 0; k < op.k; ++k)
        for (std::size_t n = 0; n < op.n; ++n) {
          const std::size_t r = op.transpose_b ? e * op.n + n : e * op.k + k;
          const double mapped = double(std::fma(float(affine.values[r]), float(B(k, n)),
                                                float(affine.values[affine_rows + r])));
          B(k, n) = std::max(
              cooperative ? mapped : affine.values[r] * B(k, n) + affine.values[affine_rows + r],
              0.0);
        }
    if (cooperative) {
      A = A.unaryExpr(
          [](double v) { return double(float16_to_float(float_to_float16(float(v)))); });
      B = B.unaryExpr(
          [](double v) { return double(float16_to_float(float_to_float16(float(v)))); });
    }
    const RowMatrix C = A * B;
    const RowMatrix magnitude = A.cwiseAbs() * B.cwiseAbs();
    const std::size_t base = op.offset_c + e * stride_c;
    for (std::size_t m = 0; m < op.m; ++m)
      for (std::size_t n = 0; n < op.n; ++n) {
        const std::size_t at = base + m * ldc + n;
        double v = C(m, n) + op.beta * c.values[at];
        if (hc.bias) v += bias.values[m];
        if (hc.addend) v += addend.values[at];
        const std::size_t column = 2 * (std::size_t(e) * op.n + n);
        if (hc.divided) v /= divisor.values[column] + divisor.values[column + 1];
        expected[at] = v;
        if (cooperative) staged_rounding[at] = 0x1p-10 * magnitude(m, n);
      }
  }
  double scale = 0;
  for (const double v : expected) scale = std::max(scale, std::fabs(v));
  const double rounding = hc.c == Element::kFloat16 ? 0x1p-10 : 0.0;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!(std::fabs(out[i] - expected[i]) <=
          rounding * std::fabs(expected[i]) + staged_rounding[i] + 1e-5 * scale))
      ++bad;
  EXPECT_EQ(bad, 0u) << "M=" << op.m << " N=" << op.n << " K=" << op.k << " batch=" << op.batch
                     << " transB=" << op.transpose_b << " A " << rt::element_name(hc.a) << " B "
                     << rt::element_name(hc.b) << " C " << rt::element_name(hc.c)
                     << (config ? " config " + config->describe() : std::string());
}

// Every family, the storage-buffer configurations included (a float16 map forces the texel twin);
// nullptr: the device's default.
const rt::MatmulConfig* const kFamilies[] = {
    nullptr,    &kRegisterBlocked,         &kSharedTiled,
    &kOddTiles, &kRegistersUnsharedTexels, &kOddTilesTexels};

class MatmulHalfTest : public VulkanTest {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    if (!ctx().device().supports_float16())
      GTEST_SKIP() << ctx().device().name << " lacks " << ctx().device().float16_missing();
  }
};

// The half mode's forward convs: W float32, X and Y float16 (conv1 reads a float32 input), with
// the norm chain fused into the load, a residual addend, or beta = 1 (the shortcut's sum).
TEST_F(MatmulHalfTest, ConvForwardWritesFloat16) {
  std::uint32_t seed = 10;
  for (const rt::MatmulConfig* config : kFamilies) {
    check_half_case(ctx(), {batched_conv_op()}, config, seed++);
    check_half_case(ctx(), {batched_conv_op(), Element::kFloat32, Element::kFloat32}, config,
                    seed++);
    check_half_case(
        ctx(),
        {batched_conv_op(), Element::kFloat32, Element::kFloat16, Element::kFloat16, true, true},
        config, seed++);
    check_half_case(ctx(),
                    {batched_conv_op(), Element::kFloat32, Element::kFloat16, Element::kFloat16,
                     true, true, true},
                    config, seed++);
    rt::MatmulOp accumulate = batched_conv_op();
    accumulate.beta = 1.0f;
    check_half_case(ctx(), {accumulate}, config, seed++);
  }
  check_half_case(ctx(),
                  {matmul_op(128, 128, 2000), Element::kFloat32, Element::kFloat16,
                   Element::kFloat16, true, true, true},
                  nullptr, seed++);
}

// The backward products of half mode read float16 maps into float32 results: dW = dY·Xᵀ (X
// float16, transposed, with and without the norm chain) and dS = d_outᵀ·X.
TEST_F(MatmulHalfTest, BackwardProductsReadFloat16) {
  std::uint32_t seed = 60;
  for (const rt::MatmulConfig* config : kFamilies) {
    const rt::MatmulOp d_w = batched_transposed_b_op();
    check_half_case(ctx(), {d_w, Element::kFloat32, Element::kFloat16, Element::kFloat32, false},
                    config, seed++);
    check_half_case(ctx(),
                    {d_w, Element::kFloat32, Element::kFloat16, Element::kFloat32, false, true},
                    config, seed++);
    rt::MatmulOp d_s = matmul_op(17, 24, 101, true, false);
    check_half_case(ctx(), {d_s, Element::kFloat32, Element::kFloat16, Element::kFloat32, false},
                    config, seed++);
  }
}

// C at an element offset inside a wider map (DiffUnpool writes the second half of the
// concatenation), with a leading dimension and batch stride of its own; A at an offset.
rt::MatmulOp offset_strided_op() {
  rt::MatmulOp op = matmul_op(9, 11, 13);
  op.ldc = 16;
  op.offset_c = 7;
  op.offset_a = 3;
  op.batch = 2;
  op.batch_stride_a = 9 * 11 + 1;
  op.batch_stride_b = 11 * 13;
  op.batch_stride_c = 9 * 16 + 3;
  return op;
}

// offset_strided_op with float16 A.
TEST_F(MatmulHalfTest, OffsetsStridesAndFloat16A) {
  const rt::MatmulOp op = offset_strided_op();
  std::uint32_t seed = 90;
  for (const rt::MatmulConfig* config : kFamilies)
    check_half_case(ctx(), {op, Element::kFloat16, Element::kFloat16, Element::kFloat16}, config,
                    seed++);
}

// The pooling products of half mode: DiffPool's out = X·Eᵀ / normalizer (X float16, transposed
// E) and DiffUnpool's out = X_down·E / normalizer into the concatenation at an offset, float16
// results from chunked sums.
TEST_F(MatmulHalfTest, PoolingProductsReadAndWriteFloat16) {
  std::uint32_t seed = 120;
  for (const rt::MatmulConfig* config : kFamilies) {
    const rt::MatmulOp pool = batched_transposed_b_op();
    check_half_case(
        ctx(),
        {pool, Element::kFloat16, Element::kFloat32, Element::kFloat16, false, false, false, true},
        config, seed++);
    rt::MatmulOp unpool = matmul_op(24, 13, 101);
    unpool.batch = 2;
    unpool.batch_stride_a = 24 * 13;
    unpool.batch_stride_b = 13 * 101;
    unpool.batch_stride_c = 48 * 101;
    unpool.offset_c = 24 * 101;
    check_half_case(ctx(),
                    {unpool, Element::kFloat16, Element::kFloat32, Element::kFloat16, false, false,
                     false, true},
                    config, seed++);
  }
}

// The cooperative kernel's configurations: emulated on every device, VK_NV where the device has
// it; the tiles for what it does not serve are the device's register-blocked ones.
std::vector<rt::MatmulConfig> cooperative_configs(const rt::DeviceInfo& device) {
  rt::MatmulConfig emulated = rt::register_blocked_config(device);
  emulated.cooperative = rt::Cooperative::kEmulated;
  std::vector<rt::MatmulConfig> configs = {emulated};
  if (device.supports_cooperative_matrix()) {
    rt::MatmulConfig nvidia = rt::matmul_config_for(device);
    nvidia.cooperative = rt::Cooperative::kNvidia;
    configs.push_back(nvidia);
  }
  return configs;
}

// Every forward variant the kernel serves (bias; the norm chain fused into the load, with and
// without a residual addend; beta = 1), on shapes no workgroup tile or fragment divides: K below
// one staged tile and across several with a tail, both transposes, float16 A, offsets and strides,
// and operands read as quads.
TEST_F(MatmulHalfTest, CooperativeKernelComputesEveryForwardVariant) {
  const Element f32 = Element::kFloat32, f16 = Element::kFloat16;
  rt::MatmulOp accumulate = batched_conv_op();
  accumulate.beta = 1.0f;
  const rt::MatmulOp transposed_b = batched_transposed_b_op();
  // Rows a multiple of 4 long (padded past M, N or K), so the staging reads quads, with a partial
  // quad at the edge of the matrix: along k, along n, along m (Aᵀ) and along k of a stored Bᵀ.
  rt::MatmulOp quads = matmul_op(40, 37, 98);
  quads.lda = 40;
  quads.ldb = 100;
  quads.batch = 2;
  quads.batch_stride_b = 37 * 100;
  rt::MatmulOp quads_transposed_a = matmul_op(34, 40, 20, true, false);
  quads_transposed_a.lda = 36;
  rt::MatmulOp quads_transposed_b = matmul_op(24, 38, 13, false, true);
  quads_transposed_b.ldb = 40;
  quads_transposed_b.batch = 3;
  quads_transposed_b.batch_stride_b = 13 * 40;
  const HalfCase cases[] = {
      {batched_conv_op()},
      {batched_conv_op(), f32, f16, f16, true, true},
      {batched_conv_op(), f32, f16, f16, true, true, true},
      {accumulate},
      {matmul_op(70, 45, 150), f32, f16, f16, true, true, true},
      {matmul_op(33, 37, 19, true, false), f32, f16, f16, true, true},
      {transposed_b, f32, f16, f16, true, true},
      {offset_strided_op(), f16, f16, f16},
      {quads, f32, f16, f16, true, true, true},
      {quads_transposed_a, f32, f16, f16, true, true},
      {quads_transposed_b, f32, f16, f16, true, true},
  };
  std::uint32_t seed = 150;
  for (const rt::MatmulConfig& config : cooperative_configs(ctx().device()))
    for (const HalfCase& hc : cases) check_half_case(ctx(), hc, &config, seed++);
}

// What it does not serve takes the tiles under a cooperative configuration: a float32 B (the first
// conv), a float32 C (the backward), the pooling product (divided).
TEST_F(MatmulHalfTest, CooperativeConfigurationLeavesOtherProductsToTheTiles) {
  const Element f32 = Element::kFloat32, f16 = Element::kFloat16;
  const HalfCase cases[] = {
      {batched_conv_op(), f32, f32},
      {batched_transposed_b_op(), f32, f16, f32, false},
      {batched_transposed_b_op(), f16, f32, f16, false, false, false, true},
  };
  std::uint32_t seed = 190;
  for (const rt::MatmulConfig& config : cooperative_configs(ctx().device()))
    for (const HalfCase& hc : cases) check_half_case(ctx(), hc, &config, seed++);
}

// The VK_NV kernel is refused, naming the extension, on a device without it.
TEST_F(MatmulHalfTest, NvidiaCooperativeKernelNeedsTheExtension) {
  if (ctx().device().supports_cooperative_matrix())
    GTEST_SKIP() << ctx().device().name << " has VK_NV_cooperative_matrix";
  rt::MatmulConfig config = rt::matmul_config_for(ctx().device());
  config.cooperative = rt::Cooperative::kNvidia;
  try {
    rt::check_matmul_config(config, ctx().device());
    ADD_FAILURE() << "accepted";
  } catch (const oanet::Error& e) {
    EXPECT_NE(std::string(e.what()).find("VK_NV_cooperative_matrix"), std::string::npos)
        << e.what();
  }
}

// A float16 C is written by the fast forward variants only.
TEST_F(MatmulHalfTest, CompensatedFloat16OutputIsAnError) {
  const Array a = make_array(ctx(), 16, Element::kFloat32, 1);
  const Array c = make_array(ctx(), 16, Element::kFloat16, 2);
  rt::MatmulOp op = matmul_op(4, 4, 4);
  op.compensated = true;
  rt::Graph g(ctx());
  EXPECT_THROW(rt::record_matmul(g, op, a.range(), a.range(), c.range()), oanet::Error);
}

}  // namespace
}  // namespace oanet::test
