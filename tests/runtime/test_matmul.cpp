// The matmul kernel against Eigen (double) on aligned and odd shapes, every transpose, both tile
// variants, batching with a shared operand, bias, beta accumulation, leading dimensions and
// offsets, the affine-ReLU operand (matmul_bias_affine_relu; matmul_affine_relu transposed, for dW)
// and the residual addend (matmul_bias_affine_relu_residual).
//
// Tolerance: relative error max|gpu − ref| / max|ref| ≤ 1e-5. Float32 accumulation of K terms
// errs by about √K·2⁻²⁴ relative to the largest output (≈ 3e-6 at K = 2000), so 1e-5 leaves a
// margin of 3 while catching any indexing error (which gives errors of order 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "base/error.h"
#include "runtime/graph.h"
#include "runtime/matmul.h"
#include "tests/runtime/matmul_test_cases.h"
#include "tests/support/compare.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

constexpr double kTolerance = 1e-5;
struct Case {
  rt::MatmulOp op;
  bool with_bias = false;
  // B read as relu(scale·B + shift) per (batch entry, stored row of B: k, or n when transposed).
  bool with_affine = false;
  bool with_addend = false;  // + R, laid out like C
};

// Runs |c| on the device and checks every output element (and that padding is untouched).
void check_case(rt::Context& ctx, const Case& c, const rt::MatmulConfig* config, std::uint32_t seed) {
  const rt::MatmulOp& op = c.op;
  const std::size_t a_rows = op.transpose_a ? op.k : op.m, a_cols = op.transpose_a ? op.m : op.k;
  const std::size_t b_rows = op.transpose_b ? op.n : op.k, b_cols = op.transpose_b ? op.k : op.n;
  const std::size_t lda = op.lda ? op.lda : a_cols, ldb = op.ldb ? op.ldb : b_cols;
  const std::size_t ldc = op.ldc ? op.ldc : op.n;
  const std::size_t stride_c = op.batch_stride_c ? op.batch_stride_c : op.m * ldc;
  const std::size_t a_size = op.offset_a + (op.batch - 1) * op.batch_stride_a + a_rows * lda;
  const std::size_t b_size = op.offset_b + (op.batch - 1) * op.batch_stride_b + b_rows * ldb;
  const std::size_t c_size = op.offset_c + (op.batch - 1) * stride_c + op.m * ldc;
  const auto a = random_vector<float>(a_size, seed);
  const auto b = random_vector<float>(b_size, seed + 1);
  const auto c0 = random_vector<float>(c_size, seed + 2);
  const auto bias = random_vector<float>(op.offset_bias + op.m, seed + 3);
  const auto addend = random_vector<float>(c_size, seed + 5);
  const std::size_t affine_rows = std::size_t(op.batch) * (op.transpose_b ? op.n : op.k);
  const auto affine = random_vector<float>(2 * affine_rows, seed + 4);

  rt::Buffer a_buf = ctx.allocate_array<float>(a_size), b_buf = ctx.allocate_array<float>(b_size);
  rt::Buffer c_buf = ctx.allocate_array<float>(c_size);
  rt::Buffer bias_buf = ctx.allocate_array<float>(bias.size());
  ctx.upload(a_buf, a);
  ctx.upload(b_buf, b);
  ctx.upload(c_buf, c0);
  ctx.upload(bias_buf, bias);
  rt::Buffer affine_buf = ctx.allocate_array<float>(affine.size());
  ctx.upload(affine_buf, affine);
  const rt::BufferRange affine_range = rt::whole(affine_buf);
  rt::Buffer addend_buf = ctx.allocate_array<float>(c_size);
  ctx.upload(addend_buf, addend);
  const rt::BufferRange addend_range = rt::whole(addend_buf);
  rt::MatmulOp recorded = op;
  const rt::BufferRange bias_range = rt::whole(bias_buf);
  if (c.with_affine) recorded.prologue.affine_relu = &affine_range;
  if (c.with_addend) recorded.epilogue.addend = &addend_range;
  if (c.with_bias) recorded.epilogue.bias = &bias_range;
  rt::Graph g(ctx);
  rt::record_matmul(g, recorded, rt::whole(a_buf), rt::whole(b_buf), rt::whole(c_buf), config);
  g.run();
  const auto out = ctx.download<float>(c_buf);

  std::vector<double> expected(c0.begin(), c0.end());  // untouched padding stays c0
  for (std::uint32_t batch = 0; batch < op.batch; ++batch) {
    RowMatrix A = stored(a, op.offset_a + batch * op.batch_stride_a, a_rows, a_cols, lda);
    RowMatrix B = stored(b, op.offset_b + batch * op.batch_stride_b, b_rows, b_cols, ldb);
    if (op.transpose_a) A.transposeInPlace();
    if (op.transpose_b) B.transposeInPlace();
    if (c.with_affine) {
      for (std::size_t k = 0; k < op.k; ++k)
        for (std::size_t n = 0; n < op.n; ++n) {
          const std::size_t r = op.transpose_b ? batch * op.n + n : batch * op.k + k;
          B(k, n) = std::max(double(affine[r]) * B(k, n) + affine[affine_rows + r], 0.0);
        }
    }
    const RowMatrix C = A * B;
    const std::size_t base = op.offset_c + batch * stride_c;
    for (std::size_t m = 0; m < op.m; ++m)
      for (std::size_t n = 0; n < op.n; ++n) {
        double value = C(m, n) + op.beta * double(c0[base + m * ldc + n]);
        if (c.with_bias) value += bias[op.offset_bias + m];
        if (c.with_addend) value += addend[base + m * ldc + n];
        expected[base + m * ldc + n] = value;
      }
  }
  EXPECT_LE(relative_error(out, expected), kTolerance)
      << "M=" << op.m << " N=" << op.n << " K=" << op.k << " batch=" << op.batch
      << " transA=" << op.transpose_a << " transB=" << op.transpose_b
      << (config ? " config " + config->describe() : std::string());
}

using rt::matmul_op;

class MatmulTest : public VulkanTest {};

TEST_F(MatmulTest, OneByOne) { check_case(ctx(), {matmul_op(1, 1, 1)}, nullptr, 1); }

TEST_F(MatmulTest, SmallOddShapeEveryTransposeEveryVariant) {
  std::uint32_t seed = 10;
  for (const rt::MatmulConfig* config : kEveryFamily)
    for (bool ta : {false, true})
      for (bool tb : {false, true}) check_case(ctx(), {matmul_op(7, 13, 5, ta, tb)}, config, seed++);
}

TEST_F(MatmulTest, ShapesThatAreNotMultiplesOfAnyTile) {
  std::uint32_t seed = 30;
  for (const rt::MatmulConfig* config : kEveryFamily) {
    check_case(ctx(), {matmul_op(33, 65, 17)}, config, seed++);
    check_case(ctx(), {matmul_op(129, 3, 257, true, false)}, config, seed++);
    check_case(ctx(), {matmul_op(61, 127, 67, false, true)}, config, seed++);
  }
}

// The two benchmark shapes (M×K×N): W 128×128 times X 128×2000, and W 500×500 times X 500×128.
TEST_F(MatmulTest, ConvShape128x128x2000) { check_case(ctx(), {matmul_op(128, 128, 2000)}, nullptr, 50); }
TEST_F(MatmulTest, ConvShape500x500x128) { check_case(ctx(), {matmul_op(500, 500, 128)}, nullptr, 51); }
TEST_F(MatmulTest, LargeShapesWithTheOtherVariant) {
  check_case(ctx(), {matmul_op(128, 128, 2000)}, &kSharedTiled, 52);
  check_case(ctx(), {matmul_op(500, 500, 128, true, false)}, &kSharedTiled, 53);
}

// Conv backward shapes: dX = Wᵀ·dY, dW_b = dY_b·X_bᵀ, over a batch, in every family. Every
// dimension is a multiple of 4, so the quad loads of both operands (and of C) are taken.
TEST_F(MatmulTest, ConvBackwardTransposesBatched) {
  rt::MatmulOp d_x = matmul_op(32, 16, 200, true, false);  // W stored 16×32 (C_out×C_in)
  d_x.batch = 3;
  d_x.batch_stride_a = 0;         // the same W for every sample
  d_x.batch_stride_b = 16 * 200;  // dY_b: C_out×N
  rt::MatmulOp d_w = matmul_op(16, 200, 32, false, true);  // dY_b (16×200) · X_bᵀ (X_b 32×200)
  d_w.batch = 3;
  d_w.batch_stride_a = 16 * 200;
  d_w.batch_stride_b = 32 * 200;
  std::uint32_t seed = 60;
  for (const rt::MatmulConfig* config : kEveryFamily) {
    check_case(ctx(), {d_x}, config, seed++);
    check_case(ctx(), {d_w}, config, seed++);
  }
  check_case(ctx(), {d_x}, nullptr, seed++);
  check_case(ctx(), {d_w}, nullptr, seed++);
}

TEST_F(MatmulTest, BatchedConvForwardWithBias) {
  rt::MatmulOp op = matmul_op(24, 12, 101);
  op.batch = 4;
  op.batch_stride_b = 12 * 101;
  check_case(ctx(), {op, true}, nullptr, 70);
  check_case(ctx(), {op, true}, &kSharedTiled, 71);
}

// The fast conv forward: relu(scale·X + shift) per (sample, input channel) as X is loaded, with a
// bias and a residual (beta), on every tile family and shapes no tile divides.
TEST_F(MatmulTest, AffineReluOperandBatchedWithBiasAndResidual) {
  std::uint32_t seed = 90;
  for (const rt::MatmulConfig* config : kEveryFamily) {
    rt::MatmulOp op = batched_conv_op();
    check_case(ctx(), {op, true, true}, config, seed++);
    op.beta = 1.0f;
    check_case(ctx(), {op, true, true}, config, seed++);
  }
  rt::MatmulOp wide = matmul_op(128, 128, 2000);
  check_case(ctx(), {wide, true, true}, nullptr, seed++);
}

// The fast conv of a residual block: relu(scale·X + shift) as X is loaded, the bias, then the
// residual R, batched, on every tile family, with shapes no tile divides and with C (and so R) at
// an offset with a leading dimension and batch stride of its own.
TEST_F(MatmulTest, AffineReluOperandWithResidualAddend) {
  std::uint32_t seed = 140;
  for (const rt::MatmulConfig* config : kEveryFamily) {
    rt::MatmulOp op = batched_conv_op();
    check_case(ctx(), {op, true, true, true}, config, seed++);
    op.ldc = 104;
    op.offset_c = 4;
    op.batch_stride_c = 24 * 104 + 8;
    check_case(ctx(), {op, true, true, true}, config, seed++);
  }
  check_case(ctx(), {matmul_op(128, 128, 2000), true, true, true}, nullptr, seed++);
}

// The fast conv backward's dW_b = dY_b·relu(scale·X_b + shift)ᵀ: the affine per (sample, input
// channel) is per column of op(B) = Xᵀ, without a bias, batched, on every tile family and shapes no
// tile divides (the K tail of the subgroup chunks included: K = 101).
TEST_F(MatmulTest, AffineReluTransposedOperandBatched) {
  std::uint32_t seed = 120;
  for (const rt::MatmulConfig* config : kEveryFamily) {
    check_case(ctx(), {batched_transposed_b_op(), false, true}, config, seed++);
  }
  rt::MatmulOp d_w = matmul_op(128, 2000, 128, false, true);
  check_case(ctx(), {d_w, false, true}, nullptr, seed++);
}

TEST_F(MatmulTest, BetaAccumulatesLeadingDimensionsAndOffsets) {
  rt::MatmulOp op = matmul_op(9, 11, 13);
  op.beta = 1.0f;  // gradient accumulation: C += A·B
  op.lda = 15;
  op.ldb = 14;
  op.ldc = 16;
  op.offset_a = 3;
  op.offset_b = 5;
  op.offset_c = 7;
  op.offset_bias = 2;
  op.batch = 2;
  op.batch_stride_a = 9 * 15 + 1;
  op.batch_stride_b = 11 * 14 + 2;
  op.batch_stride_c = 9 * 16 + 3;
  for (const rt::MatmulConfig* config : kEveryFamily) check_case(ctx(), {op, true}, config, 80);
  op.beta = 0.5f;
  check_case(ctx(), {op}, nullptr, 81);
}

// A texel configuration binds A and B as texel buffers (the matmul*_texel modules) where the
// device has them, and the storage-buffer modules otherwise.
TEST_F(MatmulTest, TexelConfigurationsRunTheTexelModules) {
  rt::Buffer a = ctx().allocate_array<float>(64), b = ctx().allocate_array<float>(64),
             c = ctx().allocate_array<float>(64);
  rt::Graph graph(ctx(), {.profile = true});
  rt::record_matmul(graph, matmul_op(8, 8, 8), rt::whole(a), rt::whole(b), rt::whole(c),
                    &kRegistersWideTexels);
  rt::record_matmul(graph, matmul_op(8, 8, 8), rt::whole(a), rt::whole(b), rt::whole(c),
                    &kRegistersWide);
  graph.run();
  const std::vector<rt::NodeTiming> nodes = graph.timings();
  if (nodes.empty()) GTEST_SKIP() << "no timestamps on " << ctx().device().name;
  ASSERT_EQ(nodes.size(), 2u);
  const bool texels = ctx().device().max_texel_buffer_elements > 0;
  EXPECT_EQ(nodes[0].label.ends_with("_texel"), texels) << nodes[0].label;
  EXPECT_FALSE(nodes[1].label.ends_with("_texel")) << nodes[1].label;
}

TEST_F(MatmulTest, ConfigForThisDeviceFitsItsLimits) {
  const rt::MatmulConfig config = rt::matmul_config_for(ctx().device());
  EXPECT_NO_THROW(rt::check_matmul_config(config, ctx().device()));
  rt::MatmulConfig too_big{32, 32, 4, 4, 64};  // 2 × 64·128 floats = 64 KiB of shared memory
  rt::DeviceInfo small = ctx().device();
  small.max_shared_memory_bytes = 32768;
  EXPECT_THROW(rt::check_matmul_config(too_big, small), oanet::Error);
}

// The kernel's own bound on the register tile, whatever the device: a cached 4096 compiled for
// minutes.
TEST_F(MatmulTest, RegisterTileBeyondTheKernelIsAnError) {
  EXPECT_NO_THROW(rt::check_matmul_config({8, 1, 32, 16, 0}, ctx().device()));
  EXPECT_THROW(rt::check_matmul_config({8, 1, 33, 1, 0}, ctx().device()), oanet::Error);
  EXPECT_THROW(rt::check_matmul_config({8, 1, 1, 4096, 0}, ctx().device()), oanet::Error);
  EXPECT_THROW(rt::check_matmul_config({8, 1, 32, 32, 0}, ctx().device()), oanet::Error);
  // Sides whose product wraps 32 bits are refused before the product is taken.
  EXPECT_THROW(rt::check_matmul_config({65536, 65536, 4, 4, 0}, ctx().device()), oanet::Error);
}

TEST_F(MatmulTest, OperandTooSmallForItsShapeIsAnError) {
  rt::Buffer a = ctx().allocate_array<float>(10), b = ctx().allocate_array<float>(10);
  rt::Buffer c = ctx().allocate_array<float>(10);
  rt::Graph g(ctx());
  EXPECT_THROW(rt::record_matmul(g, matmul_op(4, 4, 4), rt::whole(a), rt::whole(b), rt::whole(c)), oanet::Error);
}

}  // namespace
}  // namespace oanet::test
