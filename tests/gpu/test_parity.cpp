// Parity of the Vulkan network with the published model on the fixtures
// (../shared/fixtures/oanet-parity/README.md), through the same code the CPU reference is checked
// with (host/reference/parity.h): per group, error ≤ 3 × the published code's own float32 error,
// never required below 1e-6. The training-mode stage-0 activations are compared too (the Vulkan
// network exposes them). The tiny fixture ships in tests/data; the default-size one (C = 128,
// K = 500, N = 1000) runs when ../shared is present.
#include <gtest/gtest.h>

#include <cstdio>

#include "host/reference/parity.h"
#include "layers/vulkan_backend.h"
#include "tests/runtime/vulkan_test_context.h"
#include "tests/support/compare.h"

namespace oanet::test {
namespace {

void check_fixture(rt::Context& context, const std::string& path) {
  using namespace reference;
  const ParityFixture fixture = ParityFixture::load(path);
  layers::VulkanBackend backend(fixture.config, context);
  ParityRun run = run_backend_parity(backend, fixture);
  // The step's forward ran from the fixture's state with lr 0: its stored module outputs are the
  // training-mode activations of stage 0.
  layers::VulkanNetwork& net = backend.network(static_cast<std::uint32_t>(fixture.batch.batch),
                                               static_cast<std::uint32_t>(fixture.batch.points));
  std::map<std::string, std::vector<double>> activations;
  for (const std::string& module : kParityActivationModules) {
    const std::vector<float> a = net.activation(0, module);
    activations[module] = std::vector<double>(a.begin(), a.end());
  }
  run.activations = activations;
  const auto groups = compare_parity(fixture, run, ParityPrecision::kFloat);
  EXPECT_EQ(groups.size(), 7u + 2u * fixture.config.stages() + 1u);
  for (const ParityGroup& g : groups) {
    std::printf("  vulkan %-36s error %.3e  tolerance %.3e  %s\n", g.name.c_str(), g.error,
                g.tolerance, g.passed ? "pass" : "FAIL");
    EXPECT_TRUE(g.compared) << g.name;
    EXPECT_TRUE(g.passed) << g.name << ": error " << g.error << " > tolerance " << g.tolerance;
  }
  EXPECT_EQ(backend.state().parameters, fixture.state.parameters) << "lr 0 moved a parameter";
}

TEST_F(VulkanTest, ParityTinyFixture) {
  check_fixture(ctx(), test_data_path("tiny_C32_K16_seed2_B2_N200.h5"));
}

TEST_F(VulkanTest, ParityDefaultFixtureWhenShared) {
  const std::string path = shared_path("fixtures/oanet-parity/default_seed0_B2_N1000.h5");
  if (path.empty()) GTEST_SKIP() << "../shared is not present";
  check_fixture(ctx(), path);
}

}  // namespace
}  // namespace oanet::test
