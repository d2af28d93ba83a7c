// The batched transpose (layers/pointwise_ops: record_transpose) against the CPU reference, on
// both kernels: the shared-memory tile (transpose_forward, any shape) and the 4×4 register blocks
// (transpose_blocks_forward and its texel twin, both axes multiples of 4), and the float16 twins
// of both (the *_half kernels of --precision half's maps), overwriting and adding, on shapes that
// are and are not multiples of 4 and of the workgroup. A transpose moves values, so the result is
// exact (adding: the float sum of the two values, rounded once to the map's element).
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
  bool half = false;    // float16 maps
};

class TransposeKernels : public GpuLayerTest,
                         public ::testing::WithParamInterface<std::tuple<Shape, Kernel>> {};

TEST_P(TransposeKernels, MatchesTheReferenceOverwritingAndAdding) {
  const auto [s, kernel] = GetParam();
  tuning_.transpose_blocks = kernel.blocks;
  tuning_.texels = kernel.texels;
  if (kernel.half && !ctx().device().supports_float16())
    GTEST_SKIP() << ctx().device().name << " lacks " << ctx().device().float16_missing();
  const std::size_t n = std::size_t(s.batch) * s.rows * s.cols;
  auto x = random_vector<double>(n, 7);
  auto base = random_vector<double>(n, 8);
  const rt::Element element = kernel.half ? rt::Element::kFloat16 : rt::Element::kFloat32;
  const auto upload = [&](std::vector<double>& v) {  // rounds v to the map's element
    if (kernel.half) return device_half(v);
    for (double& e : v) e = float(e);
    return device(v);
  };
  const auto stored = [&](double v) { return kernel.half ? round_to_float16(float(v)) : float(v); };
  for (layers::Store store : {layers::Store::kOverwrite, layers::Store::kAdd}) {
    SCOPED_TRACE(store == layers::Store::kAdd ? "add" : "overwrite");
    use_precision(kernel.half ? layers::Precision::kHalf : layers::Precision::kFast);
    rt::Buffer x_d = upload(x), y_d = upload(base);
    std::vector<double> expected(n);
    reference::transpose_samples(expected.data(), x.data(),
                                 reference::FeatureShape{s.batch, s.rows, s.cols});
    const auto x_map = [&](const rt::Buffer& b, std::uint32_t rows, std::uint32_t cols) {
      return layers::FeatureMap{rt::element_range(b, element, 0, n), s.batch, rows, cols};
    };
    layers::record_transpose(rec(), x_map(x_d, s.rows, s.cols), x_map(y_d, s.cols, s.rows), store);
    run();
    const std::vector<float> y = kernel.half ? host_half(y_d, n) : host(y_d);
    for (std::size_t i = 0; i < n; ++i) {
      const float want = store == layers::Store::kAdd
                             ? stored(float(float(expected[i]) + float(base[i])))
                             : float(expected[i]);
      ASSERT_EQ(y[i], want) << "element " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, TransposeKernels,
    ::testing::Combine(::testing::Values(Shape{1, 4, 4}, Shape{2, 12, 500}, Shape{3, 128, 20},
                                         Shape{2, 7, 13}, Shape{1, 12, 6}),
                       ::testing::Values(Kernel{false, false}, Kernel{true, false},
                                         Kernel{true, true}, Kernel{false, false, true},
                                         Kernel{true, false, true})));

}  // namespace
}  // namespace oanet::test
