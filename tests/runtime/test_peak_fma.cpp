// The device-ceiling kernel of `oanet bench matmul` must run the FMA chains it is credited with
// (64 FLOPs per invocation per iteration): its stored value is compared with the same chains in
// double. Tolerance: 100 steps of a contraction (×0.9999) keep float rounding at a few ulps of the
// result, so 1e-5 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "runtime/peak_fma.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

class PeakFmaTest : public VulkanTest {};

// y[id] of shaders/runtime/peak_fma.comp, in double.
double peak_fma_expected(std::uint32_t id, std::uint32_t iterations, double seed) {
  const double x = seed + double(id & 7u) * 1e-3;
  double total = 0.0;
  for (int chain = 0; chain < 8; ++chain) {
    double r = x + chain;
    for (std::uint32_t i = 0; i < iterations; ++i) r = r * 0.9999 + 1e-4;
    total += 4.0 * r;  // the four lanes of a vec4 chain are equal
  }
  return total;
}

TEST_F(PeakFmaTest, StoresTheResultOfEveryChain) {
  rt::Context& context = ctx();
  const std::uint32_t local = 64, groups = 3, iterations = 100;
  rt::Buffer y = context.allocate_array<float>(std::uint64_t{local} * groups);
  rt::Graph g(context);
  rt::record_peak_fma(g, y, local, groups, iterations, 0.5f);
  g.run();
  const std::vector<float> out = context.download<float>(y);
  for (std::uint32_t id = 0; id < local * groups; ++id) {
    const double expected = peak_fma_expected(id, iterations, 0.5);
    ASSERT_NEAR(out[id], expected, 1e-5 * std::abs(expected)) << "invocation " << id;
  }
}

}  // namespace
}  // namespace oanet::test
