// `oanet bench` end to end, sized to finish in seconds on lavapipe: every report it promises is
// there (both devices in one run, FLOPs, GFLOP/s, the matmul ceiling, peak memory, per-layer and
// per-kernel GPU times), the JSON parses as the fields a script reads, and bad options are usage
// errors. The figures themselves are not checked (they are the device's): only that they are
// positive where a measurement must be.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "tests/support/cli_run.h"

namespace oanet {
namespace {

using test::run_cli;

// Exit status 4: no Vulkan device on this machine (the CLI says so); the test does not apply.
#define SKIP_WITHOUT_VULKAN(result) \
  if ((result).exit_code == 4) GTEST_SKIP() << (result).output

// The first number after "key": in a JSON text (-1 when absent).
double json_field(const std::string& json, const std::string& key) {
  std::smatch m;
  const std::regex pattern("\"" + key + "\": ([-0-9.eE+]+)");
  return std::regex_search(json, m, pattern) ? std::stod(m[1]) : -1.0;
}

TEST(Bench, ModelOnBothDevicesInOneRun) {
  const auto r = run_cli("bench model --device all --batches 1 --points 64 --repeats 1");
  SKIP_WITHOUT_VULKAN(r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("CPU reference (float)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Vulkan network (float)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("of matmul"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("device MiB"), std::string::npos) << r.output;
}

TEST(Bench, ModelProfileAndJson) {
  const auto r = run_cli("bench model --device vulkan --batches 1 --points 64 --repeats 1 --profile");
  SKIP_WITHOUT_VULKAN(r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("GPU time per layer"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPU time per kernel"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("matmul_compensated_bias"), std::string::npos) << r.output;
  const auto json = run_cli("bench model --device vulkan --batches 1 --points 64 --repeats 1 --json");
  ASSERT_EQ(json.exit_code, 0) << json.output;
  EXPECT_GT(json_field(json.output, "forward_s"), 0) << json.output;
  EXPECT_GT(json_field(json.output, "train_step_gflops"), 0) << json.output;
  EXPECT_GT(json_field(json.output, "device_mib"), 0) << json.output;
}

TEST(Bench, MatmulAgainstItsCeiling) {
  const auto r = run_cli("bench matmul --repeats 1 --json");
  SKIP_WITHOUT_VULKAN(r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(json_field(r.output, "device_ceiling_gflops"), 0) << r.output;
  EXPECT_GT(json_field(r.output, "vulkan_gflops"), 0) << r.output;
  EXPECT_GT(json_field(r.output, "eigen_gflops"), 0) << r.output;
}

TEST(Bench, UsageErrors) {
  EXPECT_EQ(run_cli("bench model --device gpu").exit_code, 2);
  EXPECT_EQ(run_cli("bench model --batches 0").exit_code, 2);
  EXPECT_EQ(run_cli("bench matmul --tiles 1,2,3").exit_code, 2);
  EXPECT_EQ(run_cli("bench nothing").exit_code, 2);
}

}  // namespace
}  // namespace oanet
