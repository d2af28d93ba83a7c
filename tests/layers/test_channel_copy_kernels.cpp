// The channel copy (layers/pointwise_ops: record_channel_copy, concat_forward and its float16 twin
// concat_forward_half) against a plain loop: a slice of channels of one map into a slice of
// another with other channel counts, overwriting and adding, element-wise (L odd) and in quads
// (L a multiple of 4), on float32 and float16 maps. A copy moves values, so the result is exact
// (adding: the float sum of the two values, rounded once to the maps' element); every element
// outside the destination slice must be untouched. A copy between elements of two types is
// refused.
#include <gtest/gtest.h>

#include "base/error.h"
#include "layers/pointwise_ops.h"
#include "tests/layers/gpu_test_support.h"

namespace oanet::test {
namespace {

struct Copy {
  std::uint32_t batch, length;
  std::uint32_t src_channels, src_offset, dst_channels, dst_offset, channels;
};

class ChannelCopyKernels : public GpuLayerTest,
                           public ::testing::WithParamInterface<std::tuple<Copy, bool /*half*/>> {};

TEST_P(ChannelCopyKernels, MatchesALoopOverwritingAndAdding) {
  const auto [c, half] = GetParam();
  if (half && !ctx().device().supports_float16())
    GTEST_SKIP() << ctx().device().name << " lacks " << ctx().device().float16_missing();
  const rt::Element element = half ? rt::Element::kFloat16 : rt::Element::kFloat32;
  const std::size_t src_n = std::size_t(c.batch) * c.src_channels * c.length;
  const std::size_t dst_n = std::size_t(c.batch) * c.dst_channels * c.length;
  for (layers::Store store : {layers::Store::kOverwrite, layers::Store::kAdd}) {
    SCOPED_TRACE(store == layers::Store::kAdd ? "add" : "overwrite");
    auto src = random_vector<double>(src_n, 3), dst = random_vector<double>(dst_n, 4);
    const auto upload = [&](std::vector<double>& v) {  // rounds v to the maps' element
      if (half) return device_half(v);
      for (double& e : v) e = float(e);
      return device(v);
    };
    rt::Buffer src_d = upload(src), dst_d = upload(dst);
    use_precision(half ? layers::Precision::kHalf : layers::Precision::kFast);
    const layers::FeatureMap src_map{rt::element_range(src_d, element, 0, src_n), c.batch,
                                     c.src_channels, c.length};
    const layers::FeatureMap dst_map{rt::element_range(dst_d, element, 0, dst_n), c.batch,
                                     c.dst_channels, c.length};
    layers::record_channel_copy(rec(), src_map, c.src_offset, dst_map, c.dst_offset, c.channels,
                                store);
    run();
    std::vector<double> want = dst;
    for (std::uint32_t b = 0; b < c.batch; ++b)
      for (std::uint32_t ch = 0; ch < c.channels; ++ch)
        for (std::uint32_t i = 0; i < c.length; ++i) {
          const double v =
              src[(std::size_t(b) * c.src_channels + c.src_offset + ch) * c.length + i];
          double& d = want[(std::size_t(b) * c.dst_channels + c.dst_offset + ch) * c.length + i];
          if (store == layers::Store::kOverwrite) {
            d = v;
          } else {
            const float sum = float(d) + float(v);
            d = half ? round_to_float16(sum) : sum;
          }
        }
    const std::vector<float> got = half ? host_half(dst_d, dst_n) : host(dst_d);
    for (std::size_t i = 0; i < dst_n; ++i) ASSERT_EQ(got[i], float(want[i])) << "element " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, ChannelCopyKernels,
    ::testing::Combine(::testing::Values(Copy{2, 37, 12, 0, 24, 0, 12},    // concat, first half
                                         Copy{2, 36, 12, 0, 24, 12, 12},   // second half, quads
                                         Copy{3, 101, 24, 12, 12, 0, 12},  // a slice back out
                                         Copy{1, 500, 8, 0, 8, 0, 8}),     // a whole map
                       ::testing::Bool()));

class ChannelCopyElements : public GpuLayerTest {};

TEST_F(ChannelCopyElements, ACopyBetweenFloat32AndFloat16IsRefused) {
  if (!ctx().device().supports_float16()) GTEST_SKIP() << ctx().device().float16_missing();
  rt::Buffer a = zeros(64), b = zeros(64);
  const layers::FeatureMap f32{rt::float_range(a, 0, 64), 1, 4, 16};
  const layers::FeatureMap f16{rt::element_range(b, rt::Element::kFloat16, 0, 64), 1, 4, 16};
  use_precision(layers::Precision::kHalf);
  EXPECT_THROW(layers::record_channel_copy(rec(), f32, 0, f16, 0, 4, layers::Store::kOverwrite),
               oanet::Error);
  EXPECT_THROW(layers::record_transpose(rec(), f16, {rt::float_range(a, 0, 64), 1, 16, 4},
                                        layers::Store::kOverwrite),
               oanet::Error);
}

}  // namespace
}  // namespace oanet::test
