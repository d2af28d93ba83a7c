// The CPU reference's footprint (host/reference/reference_footprint.h) against the heap a forward
// really keeps, and the refusal of a shape that does not fit before anything is allocated.
//
// The heap in use is glibc's mallinfo2 (arena and mmapped bytes); the model's saved vectors are
// allocated on this thread and stay allocated after the forward, so the growth across a first
// forward is what it keeps (its temporaries are freed by then). Tolerance 2%: the footprint
// leaves out the per-channel statistics (B·C floats per norm) and allocator overhead; measured
// 0.1% (published model) and 0.6% (C 4).
#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdint>
#include <limits>
#include <string>

#include "base/error.h"
#include "host/reference/cpu_backend.h"
#include "host/reference/oanet_model.h"
#include "host/reference/reference_footprint.h"
#include "tests/reference/gradient_check.h"
#include "tests/support/random_batch.h"

namespace oanet::reference {
namespace {

std::uint64_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

// Bytes the first forward at (B, N) leaves allocated.
double kept_by_forward(const ModelConfig& config, std::int64_t batch, std::int64_t points) {
  OanetModel<float> model(config);
  const auto inputs = ModelInputs<float>::from_batch(test::random_batch(batch, points, 0, 7));
  const std::uint64_t before = heap_in_use();
  model.forward(inputs, true);
  return static_cast<double>(heap_in_use() - before);
}

TEST(ReferenceFootprint, SavedBytesAreWhatTheForwardKeeps) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "AddressSanitizer replaces glibc's allocator, whose mallinfo2 this test reads";
#endif
  ModelConfig published;  // C 128, K 500, depth 12, 2 stages
  ModelConfig small = test::tiny_config();
  small.iter_num = 2;  // three stages, the later ones with the residual channels
  small.net_depth = 6;
  for (const auto& [config, batch, points] :
       {std::tuple{published, 1, 700}, std::tuple{small, 3, 257}}) {
    SCOPED_TRACE("C " + std::to_string(config.net_channels) + ", B " + std::to_string(batch) +
                 ", N " + std::to_string(points));
    const double kept = kept_by_forward(config, batch, points);
    const double estimate = static_cast<double>(reference_saved_bytes(config, batch, points));
    EXPECT_NEAR(estimate, kept, 0.02 * kept);
  }
}

TEST(ReferenceFootprint, TrainingNeedsMoreAndGrowsWithTheShape) {
  const ModelConfig config;
  EXPECT_GT(reference_peak_bytes(config, 1, 1000, true), reference_peak_bytes(config, 1, 1000, false));
  EXPECT_NEAR(double(reference_saved_bytes(config, 4, 1000)),
              4.0 * double(reference_saved_bytes(config, 1, 1000)), 1.0);
  EXPECT_GT(reference_saved_bytes(config, 1, 2000), reference_saved_bytes(config, 1, 1000));
}

TEST(ReferenceFootprint, AShapeBeyondTheMemoryIsRefusedWithTheSizes) {
  const ModelConfig config;
  const std::uint64_t need = reference_peak_bytes(config, 1, 16384, true);
  EXPECT_NO_THROW(check_reference_fits(config, 1, 16384, true, 0, need));
  try {
    check_reference_fits(config, 1, 16384, true, 0, need / 2);
    FAIL() << "a shape needing twice the available memory passed";
  } catch (const ShapeTooLarge& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("N = 16384"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(need >> 20) + " MiB"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string((need / 2) >> 20) + " MiB are available"), std::string::npos)
        << m;
    EXPECT_NE(m.find("N up to 8"), std::string::npos) << m;  // about half: 8xxx
  }
  // What the model already holds for a larger shape counts as available to it.
  EXPECT_NO_THROW(check_reference_fits(config, 1, 16384, true, need, 0));
}

// The backend refuses before it allocates: the heap is where it was, and the model still runs a
// shape that fits.
TEST(ReferenceFootprint, TheBackendRefusesAnImpossibleShapeWithoutAllocating) {
  const ModelConfig config = test::tiny_config();
  CpuBackend backend(config);
  const std::int64_t points = std::numeric_limits<std::int32_t>::max();
  Batch huge;  // the shape alone: the check comes before the batch's data is read
  huge.batch = 1 << 20;
  huge.points = points;
  const std::uint64_t before = heap_in_use();
  EXPECT_THROW(backend.forward(huge, false), ShapeTooLarge);
  EXPECT_THROW(backend.train_step(huge, 0, LossConfig{}, AdamConfig{}), ShapeTooLarge);
  EXPECT_LT(heap_in_use(), before + (1 << 20));
  EXPECT_NO_THROW(backend.forward(test::random_batch(1, 40, 0, 9), false));
}

}  // namespace
}  // namespace oanet::reference
