// The batched transpose (layers/pointwise_ops: record_transpose) against the CPU reference, on
// both kernels: the shared-memory tile (transpose_forward, any shape) and the 4×4 register blocks
// (transpose_blocks_forward and its texel twin, both axes multiples of 4), overwriting and adding,
// on shapes that are and are not multiples of 4 and of the workgroup. A transpose moves floats, so
// the result is exact.
#include <gtest/gtest.h>

#include "host/reference/pointwise.h"
#include "layers/pointwise_ops.h"
#include "tests/layers/gpu_test_support.h"

namespace oanet::test {
namespace {

struct Shape {
  std::uint32_t batch, rows, cols;  // x is B×R×Q
};

struct Kernel {
  bool blocks, texels;  // KernelTuning::transpose_blocks, ::texels
};

class TransposeKernels : public GpuLayerTest,
                         public ::testing::WithParamInterface<std::tuple<Shape, Kernel>> {};

TEST_P(TransposeKernels, MatchesTheReferenceOverwritingAndAdding) {
  const auto [s, kernel] = GetParam();
  tuning_.transpose_blocks = kernel.blocks;
  tuning_.texels = kernel.texels;
  const std::size_t n = std::size_t(s.batch) * s.rows * s.cols;
  const auto x = random_vector<float>(n, 7);
  const auto base = random_vector<float>(n, 8);
  std::vector<double> expected(n);
  const std::vector<double> xd(x.begin(), x.end());
  reference::transpose_samples(expected.data(), xd.data(),
                               reference::FeatureShape{s.batch, s.rows, s.cols});
  for (layers::Store store : {layers::Store::kOverwrite, layers::Store::kAdd}) {
    SCOPED_TRACE(store == layers::Store::kAdd ? "add" : "overwrite");
    use_precision(layers::Precision::kFast);
    rt::Buffer x_d = device(x), y_d = device(base);
    layers::record_transpose(rec(), map(x_d, s.batch, s.rows, s.cols),
                             map(y_d, s.batch, s.cols, s.rows), store);
    run();
    const std::vector<float> y = host(y_d);
    for (std::size_t i = 0; i < n; ++i) {
      const float want =
          store == layers::Store::kAdd ? float(expected[i]) + base[i] : float(expected[i]);
      ASSERT_EQ(y[i], want) << "element " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, TransposeKernels,
    ::testing::Combine(::testing::Values(Shape{1, 4, 4}, Shape{2, 12, 500}, Shape{3, 128, 20},
                                         Shape{2, 7, 13}, Shape{1, 12, 6}),
                       ::testing::Values(Kernel{false, false}, Kernel{true, false},
                                         Kernel{true, true})));

}  // namespace
}  // namespace oanet::test
