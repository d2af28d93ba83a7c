// Parity of the Vulkan network with the published model on the fixtures
// (../shared/fixtures/oanet-parity/README.md), through the same code the CPU reference is checked
// with (host/reference/parity.h), run by backends/vulkan_parity.h as `oanet check-parity` runs
// it. The training-mode stage-0 activations are compared too (the Vulkan network exposes them). The
// tiny fixture ships in tests/fixtures; the default-size one (C = 128, K = 500, N = 1000) runs when
// ../shared is present.
//
// Tolerances: the fixture's rule, 3 × the published code's own float32 error (never below 1e-6),
// for every group of the tiny fixture. On the default fixture a group may instead stay within its
// one-ulp noise floor (host/reference/parity_noise_floor.h: the largest error of the double
// reference over 3 draws of the parameters moved one ulp): there the second stage amplifies the
// first stage's E error ~10²× through the episym residual of a point near the epipole, and
// eval/e_hat meets or misses the 3× rule by the luck of the rounding (one-ulp draws alone span
// 1.5e-5 … 3.5e-5 against 2.4e-5; this network lands at 1.5e-5, matching the CPU reference's
// float path module by module in stage 0, docs/numerics.md "Accuracy").
// `oanet check-parity` reports the strict 3× verdict for every group.
// The fast precision mode (plain float32 convolutions and statistics, layers/precision.h) is held
// to the same bounds: the tiny fixture's strict rule in every group, the default fixture's rule or
// noise floor (eval/e_hat has landed between 2.3e-5, 0.97–0.99× the rule, and 3.3e-5, 1.4×, inside
// the floor; docs/numerics.md).
// The half mode (float16 maps) is held to the float rule scaled by 2⁻¹¹ / 2⁻²⁴ = 8192
// (host/reference/parity.h), strictly, on both fixtures: its largest error is 0.24× that rule
// (default fixture, eval/e_hat 4.5e-2; docs/numerics.md). So is the half mode whose forward
// products run on the cooperative-matrix kernel (runtime/matmul_cooperative.h; here its emulated
// fragments, chosen through a tuning cache of the test's own), which also rounds the weights and
// the normalized conv inputs to float16.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "backends/vulkan_parity.h"
#include "host/reference/parity.h"
#include "host/reference/parity_noise_floor.h"
#include "layers/vulkan_backend.h"
#include "runtime/matmul_tuner.h"
#include "runtime/matmul_tuning_cache.h"
#include "tests/support/compare.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

constexpr int kStrict = 0;
constexpr int kNoiseFloorDraws = 3;  // the default fixture (see above)

// |floor_draws| kStrict: every group to the fixture's 3× rule; otherwise to the larger of it and
// the group's one-ulp noise floor over that many draws. |cooperative|: the kind the backend's
// tuning must name.
void check_fixture(rt::Context& context, const std::string& path, int floor_draws,
                   layers::Precision precision,
                   std::optional<rt::Cooperative> cooperative = std::nullopt) {
  using namespace reference;  // NOLINT: ParityFixture, ParityRun, kParityFloatFloor, …
  const ParityFixture fixture = ParityFixture::load(path);
  layers::NetworkOptions options;
  options.precision = precision;
  layers::VulkanBackend backend(fixture.config, context, options);
  if (cooperative) {
    ASSERT_TRUE(backend.tuning().matmul);
    ASSERT_EQ(backend.tuning().matmul->overall.cooperative, *cooperative);
  }
  const ParityRun run = backends::run_vulkan_parity(backend, fixture);
  const bool half = precision == layers::Precision::kHalf;
  const auto groups =
      compare_parity(fixture, run, half ? ParityPrecision::kHalf : ParityPrecision::kFloat);
  EXPECT_EQ(groups.size(), 6u + 2u * fixture.config.stages() + 1u);  // outputs, grads, running
  const bool strict = floor_draws == kStrict;
  const ParityNoiseFloor floor =
      strict ? ParityNoiseFloor{} : parity_noise_floor(fixture, floor_draws);
  for (const ParityGroup& g : groups) {
    const double bound = strict ? g.tolerance : std::max(g.tolerance, floor.largest.at(g.name));
    std::printf("  vulkan %s %-36s error %.3e  tolerance %.3e  bound %.3e  %s\n",
                layers::precision_name(precision).c_str(), g.name.c_str(), g.error, g.tolerance,
                bound, g.passed ? "pass" : "over 3x");
    EXPECT_TRUE(g.compared) << g.name;
    EXPECT_LE(g.error, bound) << g.name;
  }
  EXPECT_EQ(backend.state().parameters, fixture.state.parameters) << "lr 0 moved a parameter";
}

TEST_F(VulkanTest, ParityTinyFixture) {
  check_fixture(ctx(), fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), kStrict,
                layers::Precision::kExact);
}

TEST_F(VulkanTest, ParityDefaultFixtureWhenShared) {
  const std::string path = shared_path("fixtures/oanet-parity/default_seed0_B2_N1000.h5");
  if (path.empty()) GTEST_SKIP() << "../shared is not present";
  check_fixture(ctx(), path, kNoiseFloorDraws, layers::Precision::kExact);
}

TEST_F(VulkanTest, ParityTinyFixtureFast) {
  check_fixture(ctx(), fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), kStrict,
                layers::Precision::kFast);
}

// The fast mode on the tiny fixture, its groups held to the rule or the one-ulp noise floor: what
// the subgroup 16 and 32 runs check (tests/CMakeLists.txt). At subgroup 32 lavapipe's reduction
// order put train/grads/weights_iter.0 at 7.82e-2, over the 3× rule (6.94e-2) and inside the
// floor (7.84e-2 over 10 to 40 draws; 7.55e-2 over 3, so this test draws 20; measured
// 2026-12-25, before DiffPool's product took e's float: 3.19e-2 since). The tiny fixture's double
// runs are cheap: 20 draws take about a second.
TEST_F(VulkanTest, ParityTinyFixtureFastWithinTheNoiseFloor) {
  check_fixture(ctx(), fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), 20, layers::Precision::kFast);
}

TEST_F(VulkanTest, ParityDefaultFixtureFastWhenShared) {
  const std::string path = shared_path("fixtures/oanet-parity/default_seed0_B2_N1000.h5");
  if (path.empty()) GTEST_SKIP() << "../shared is not present";
  check_fixture(ctx(), path, kNoiseFloorDraws, layers::Precision::kFast);
}

TEST_F(VulkanTest, ParityTinyFixtureHalf) {
  if (!ctx().device().supports_float16()) GTEST_SKIP() << ctx().device().float16_missing();
  check_fixture(ctx(), fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), kStrict,
                layers::Precision::kHalf);
}

TEST_F(VulkanTest, ParityDefaultFixtureHalfWhenShared) {
  const std::string path = shared_path("fixtures/oanet-parity/default_seed0_B2_N1000.h5");
  if (path.empty()) GTEST_SKIP() << "../shared is not present";
  if (!ctx().device().supports_float16()) GTEST_SKIP() << ctx().device().float16_missing();
  check_fixture(ctx(), path, kStrict, layers::Precision::kHalf);
}

// A tuning cache in a folder of the test's own whose choice sends half mode's forward products to
// the emulated cooperative kernel (timed on one small product: the backend trusts any cached
// choice of this device and these kernels, whatever shapes it was timed on).
class CooperativeTuningCache {
 public:
  explicit CooperativeTuningCache(rt::Context& context)
      : folder_(std::filesystem::temp_directory_path() /
                ("oanet_parity_cooperative_" + std::to_string(getpid()))) {
    if (const char* old = getenv("OANET_CACHE_DIR")) old_ = old;
    std::filesystem::remove_all(folder_);
    setenv("OANET_CACHE_DIR", folder_.c_str(), 1);
    rt::MatmulTuning tuning = rt::tune_matmul(context, {rt::matmul_op(16, 24, 32)},
                                              {rt::matmul_config_for(context.device())}, 1, 1e9);
    tuning.overall.cooperative = rt::Cooperative::kEmulated;
    rt::write_matmul_tuning(rt::matmul_tuning_cache_path(), context.device(), tuning);
  }
  ~CooperativeTuningCache() {
    if (old_)
      setenv("OANET_CACHE_DIR", old_->c_str(), 1);
    else
      unsetenv("OANET_CACHE_DIR");
    std::filesystem::remove_all(folder_);
  }

 private:
  std::filesystem::path folder_;
  std::optional<std::string> old_;
};

TEST_F(VulkanTest, ParityTinyFixtureHalfOnCooperativeFragments) {
  if (!ctx().device().supports_float16()) GTEST_SKIP() << ctx().device().float16_missing();
  const CooperativeTuningCache cache(ctx());
  check_fixture(ctx(), fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), kStrict,
                layers::Precision::kHalf, rt::Cooperative::kEmulated);
}

}  // namespace
}  // namespace oanet::test
