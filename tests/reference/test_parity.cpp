// Parity with the published model on the fixtures (../shared/fixtures/oanet-parity/README.md).
// Tolerances, per group, as the README and issue 3 define them:
//   float:  error ≤ 3 × the published code's own float32 error for that group, never below 1e-6;
//   double: every group, every stage's gradients included, ≤ 1e-7 relative to the float64 answers.
// The tiny fixture ships in tests/fixtures; the default-size one is checked when ../shared is
// present.
//
// Every float group, the later stages' included, meets the 3× rule: the float path accumulates
// its long sums (1×1 convolutions, the pool/unpool softmax and products) in double and rounds
// each output once, which keeps stage 0's e_hat error small enough that stage 1 — fed
// episym(e_hat), ~1e3 times more sensitive to e near the epipole — stays within it too.
#include <gtest/gtest.h>

#include <cstdio>

#include "base/error.h"
#include "host/reference/cpu_backend.h"
#include "host/reference/parity_noise_floor.h"
#include "host/reference/reference_parity.h"
#include "tests/support/compare.h"

namespace oanet::reference {
namespace {

const char* kTinyFixture = "tiny_C32_K16_seed2_B2_N200.h5";
const char* kDefaultFixture = "fixtures/oanet-parity/default_seed0_B2_N1000.h5";

void expect_all_groups_pass(const std::vector<ParityGroup>& groups, const std::string& label) {
  for (const ParityGroup& g : groups) {
    std::printf("  %-8s %-36s error %.3e  tolerance %.3e  %s\n", label.c_str(), g.name.c_str(),
                g.error, g.tolerance, !g.compared ? "n/a" : g.passed ? "pass" : "over tolerance");
    if (!g.compared) continue;
    EXPECT_LE(g.error, g.tolerance) << label << " " << g.name;
    EXPECT_TRUE(g.passed) << label << " " << g.name;
  }
}

TEST(Parity, TinyFixtureFloat) {
  const ParityFixture fixture = ParityFixture::load(test::fixture_path(kTinyFixture));
  const auto groups =
      compare_parity(fixture, run_reference_parity<float>(fixture), ParityPrecision::kFloat);
  EXPECT_EQ(groups.size(), 7u + 2u * fixture.config.stages());
  expect_all_groups_pass(groups, "float");
}

TEST(Parity, TinyFixtureDouble) {
  const ParityFixture fixture = ParityFixture::load(test::fixture_path(kTinyFixture));
  expect_all_groups_pass(
      compare_parity(fixture, run_reference_parity<double>(fixture), ParityPrecision::kDouble),
      "double");
}

// The interface path any backend takes (the Vulkan network reuses it): same groups, without the
// activations the interface does not expose.
TEST(Parity, TinyFixtureThroughCpuBackend) {
  const ParityFixture fixture = ParityFixture::load(test::fixture_path(kTinyFixture));
  CpuBackend backend(fixture.config);
  const auto groups =
      compare_parity(fixture, run_backend_parity(backend, fixture), ParityPrecision::kFloat);
  for (const ParityGroup& g : groups)
    EXPECT_EQ(g.compared, g.name != "train/activations_stage0") << g.name;
  expect_all_groups_pass(groups, "backend");
  // lr 0: the step left the fixture's parameters as they were.
  EXPECT_EQ(backend.state().parameters, fixture.state.parameters);
}

// A wrong answer must fail: the double run checked against the float tolerance of a perturbed
// fixture (one gradient entry of the last stage changed by 1%) does not pass that group.
TEST(Parity, DetectsAPerturbedGradient) {
  ParityFixture fixture = ParityFixture::load(test::fixture_path(kTinyFixture));
  const ParityRun run = run_reference_parity<double>(fixture);
  const ModelTables tables = build_model_tables(fixture.config);
  const TensorSpec& spec = tables.parameters.at(fixture.config.stage_prefix(1) + ".output.weight");
  fixture.gradients[spec.offset] *= 1.01;
  for (const ParityGroup& g : compare_parity(fixture, run, ParityPrecision::kDouble))
    EXPECT_EQ(g.passed, g.name != "train/grads/weights_iter.0") << g.name;
}

// The one-ulp noise floor: every group measured, each draw moves the answers far more than the
// double reference's own error (≤ 1e-7, ~1e-9 here) yet stays of the published float32 error's
// order (within 10× of it) for stage 0's outputs, and a seed gives the same floor.
TEST(Parity, OneUlpNoiseFloor) {
  const ParityFixture fixture = ParityFixture::load(test::fixture_path(kTinyFixture));
  const ParityNoiseFloor floor = parity_noise_floor(fixture, 2, 7);
  EXPECT_EQ(floor.draws, 2);
  EXPECT_EQ(floor.largest.size(), fixture.published_float32_error.size());
  for (const auto& [group, error] : floor.largest) {
    EXPECT_GT(error, 1e-8) << group;
    EXPECT_LT(error, 10 * fixture.published_float32_error.at(group)) << group;
  }
  EXPECT_EQ(parity_noise_floor(fixture, 2, 7).largest, floor.largest);
  EXPECT_THROW(parity_noise_floor(fixture, 0), oanet::Error);
}

TEST(Parity, DefaultFixtureFloatAndDouble) {
  const std::string path = test::shared_path(kDefaultFixture);
  if (path.empty()) GTEST_SKIP() << "../shared not present";
  const ParityFixture fixture = ParityFixture::load(path);
  expect_all_groups_pass(
      compare_parity(fixture, run_reference_parity<float>(fixture), ParityPrecision::kFloat),
      "float");
  expect_all_groups_pass(
      compare_parity(fixture, run_reference_parity<double>(fixture), ParityPrecision::kDouble),
      "double");
}

}  // namespace
}  // namespace oanet::reference
