// `oanet bench` end to end, sized to finish in seconds on lavapipe: every report it promises is
// there (both devices in one run, FLOPs, GFLOP/s, the matmul ceiling, peak memory, per-layer and
// per-kernel GPU times), the JSON parses as the fields a script reads, and bad options are usage
// errors. The figures themselves are not checked (they are the device's): only that they are
// positive where a measurement must be.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/support/cli_run.h"

namespace oanet {
namespace {

using nlohmann::json;
using test::run_cli;
using test::run_cli_stdout;

// Exit status 4: no Vulkan device on this machine (the CLI says so); the test does not apply.
#define SKIP_WITHOUT_VULKAN(result) \
  if ((result).exit_code == 4) GTEST_SKIP() << (result).output

// |text| as JSON; a discarded value (and the test fails) when it is not valid JSON.
json parse_json(const std::string& text) {
  json parsed = json::parse(text, nullptr, false);
  EXPECT_FALSE(parsed.is_discarded()) << "not JSON: " << text;
  return parsed;
}

// object[key] is a number > 0.
void expect_positive_number(const json& object, const std::string& key) {
  ASSERT_TRUE(object.contains(key)) << key << " missing in " << object.dump();
  ASSERT_TRUE(object[key].is_number()) << key << " in " << object.dump();
  EXPECT_GT(object[key].get<double>(), 0) << key << " in " << object.dump();
}

TEST(Bench, ModelOnBothDevicesInOneRun) {
  const auto r = run_cli("bench model --device all --batches 1 --points 64 --repeats 1");
  SKIP_WITHOUT_VULKAN(r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("CPU reference (float)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Vulkan network on"), std::string::npos) << r.output;
  // Both Vulkan modes by default, each against the matmul and the device's FMA ceiling.
  EXPECT_NE(r.output.find("\nfast "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nexact "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("of matmul"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("of ceiling"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("device MiB"), std::string::npos) << r.output;
}

TEST(Bench, ModelProfileAndJson) {
  const auto r = run_cli(
      "bench model --device vulkan --batches 1 --points 64 --repeats 1 --profile "
      "--precision fast,exact");
  SKIP_WITHOUT_VULKAN(r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("GPU time per layer"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPU time per kernel, one train step"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPU time per kernel, one eval forward"), std::string::npos) << r.output;
  // The modes record different kernels (layers/precision.h).
  EXPECT_NE(r.output.find("matmul_bias_affine_relu"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("matmul_bias_affine_relu_addend"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("matmul_affine_relu"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("matmul_bias_compensated"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("matmul_pair"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("matmul_compensated_pair"), std::string::npos) << r.output;
  const auto r_json = run_cli_stdout(
      "bench model --device vulkan --batches 1 --points 64 --repeats 1 --json --precision exact");
  ASSERT_EQ(r_json.exit_code, 0) << r_json.output;
  const json report = parse_json(r_json.output);
  ASSERT_TRUE(report.is_object()) << r_json.output;
  EXPECT_TRUE(report.at("device").is_string()) << r_json.output;
  // The tuned matmul configuration the rows ran with (its tiles, and any cooperative kind).
  EXPECT_NE(report.at("matmul_config").get<std::string>().find("outputs per invocation"),
            std::string::npos)
      << r_json.output;
  EXPECT_EQ(report.at("repeats"), 1) << r_json.output;
  expect_positive_number(report, "device_ceiling_gflops");
  const json& runs = report.at("runs");
  ASSERT_TRUE(runs.is_array()) << r_json.output;
  ASSERT_EQ(runs.size(), 1u) << r_json.output;
  EXPECT_EQ(runs[0].at("precision"), "exact") << r_json.output;
  EXPECT_EQ(runs[0].at("batch"), 1) << r_json.output;
  EXPECT_EQ(runs[0].at("points"), 64) << r_json.output;
  for (const char* key : {"forward_s", "forward_gflops", "train_step_s", "train_step_gflops",
                          "matmul_gflops", "device_mib"})
    expect_positive_number(runs[0], key);
}

// The CPU rows: the fast CPU network and the reference in one run, on the threads --threads sets
// (OpenMP's, over which the fast network's products split; more than the cores is allowed).
TEST(Bench, CpuModelBothNetworksOnTheThreadsAskedFor) {
  for (int threads : {1, 3}) {
    const auto r = run_cli_stdout(
        "bench model --device cpu --batches 1 --points 64 --repeats 1 "
        "--json --threads " +
        std::to_string(threads));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const json report = parse_json(r.output);
    ASSERT_TRUE(report.is_object()) << r.output;
    EXPECT_EQ(report.at("threads"), threads) << r.output;
    EXPECT_EQ(report.at("gemm_threads"), threads) << r.output;
    EXPECT_NE(report.at("blas").get<std::string>().find("OpenBLAS"), std::string::npos);
    const json& runs = report.at("runs");
    ASSERT_EQ(runs.size(), 2u) << r.output;
    EXPECT_EQ(runs[0].at("precision"), "fast") << r.output;
    EXPECT_EQ(runs[1].at("precision"), "float") << r.output;
    for (const json& run : runs)
      for (const char* key : {"forward_s", "forward_gflops", "forward_backward_s"})
        expect_positive_number(run, key);
  }
  const auto table = run_cli("bench model --device cpu --batches 1 --points 64 --repeats 1");
  ASSERT_EQ(table.exit_code, 0) << table.output;
  EXPECT_NE(table.output.find("fast network / reference: forward"), std::string::npos)
      << table.output;
  EXPECT_EQ(run_cli("bench model --cpu-precision double").exit_code, 2);
}

TEST(Bench, MatmulAgainstItsCeiling) {
  const auto r = run_cli_stdout("bench matmul --repeats 1 --json");
  SKIP_WITHOUT_VULKAN(r);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json report = parse_json(r.output);
  ASSERT_TRUE(report.is_object()) << r.output;
  for (const char* key : {"device", "config", "other_config"})
    EXPECT_TRUE(report.at(key).is_string()) << key << " in " << r.output;
  EXPECT_EQ(report.at("repeats"), 1) << r.output;
  expect_positive_number(report, "device_ceiling_gflops");
  const json& shapes = report.at("shapes");
  ASSERT_TRUE(shapes.is_array()) << r.output;
  ASSERT_EQ(shapes.size(), 2u) << r.output;  // 128x128x2000 and 500x500x128
  for (const json& shape : shapes) {
    for (const char* key : {"m", "k", "n"}) EXPECT_TRUE(shape.at(key).is_number_unsigned()) << key;
    for (const char* key : {"vulkan_gflops", "other_variant_gflops", "eigen_gflops",
                            "fraction_of_ceiling", "vulkan_over_eigen"})
      expect_positive_number(shape, key);
  }
  // Every kernel variant the network records has a row, timed.
  std::set<std::string> names;
  for (const json& v : report.at("variants")) {
    names.insert(v.at("name").get<std::string>());
    expect_positive_number(v, "tuned_gflops");
  }
  for (const char* name : {"matmul_bias_affine_relu", "matmul_bias_affine_relu_residual",
                           "matmul_affine_relu A*Bt (dW)", "matmul_divided",
                           "matmul_compensated_divided", "matmul_compensated_bias",
                           "matmul_divisor (float B)"})
    EXPECT_TRUE(names.count(name)) << name << " in " << r.output;
  // --precision half's float16 variants, where the selected device runs it.
  const auto devices = run_cli_stdout("devices --json");
  ASSERT_EQ(devices.exit_code, 0) << devices.output;
  const json listed = parse_json(devices.output);
  const bool half =
      listed.at("devices").at(listed.at("selected").get<std::size_t>()).at("precision_half");
  for (const char* name : {"matmul_bias_affine_relu_half", "matmul_bias_affine_relu_residual_half",
                           "matmul_divided_half"})
    EXPECT_EQ(names.count(name), half ? 1u : 0u) << name << " in " << r.output;
}

TEST(Bench, UsageErrors) {
  EXPECT_EQ(run_cli("bench model --device gpu").exit_code, 2);
  EXPECT_EQ(run_cli("bench model --batches 0").exit_code, 2);
  EXPECT_EQ(run_cli("bench model --precision quarter").exit_code, 2);
  EXPECT_EQ(run_cli("bench model --precision double").exit_code, 2);
  EXPECT_EQ(run_cli("bench matmul --tiles 1,2,3").exit_code, 2);
  EXPECT_EQ(run_cli("bench nothing").exit_code, 2);
}

}  // namespace
}  // namespace oanet
