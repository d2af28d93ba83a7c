// `oanet check-parity` end to end on the shipped tiny fixture: exit codes and output.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "host/core/hdf5_file.h"
#include "tests/support/cli_run.h"
#include "tests/support/compare.h"

namespace oanet {
namespace {

using nlohmann::json;
using test::run_cli;
using test::run_cli_stdout;
using Result = test::CliResult;

const std::string kTiny = test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5");

TEST(CheckParity, TinyFixturePassesInFloat) {
  const Result r = run_cli("check-parity " + kTiny);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("all 11 groups pass"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train/grads/weights_iter.0:median"), std::string::npos);
}

// The --json report: an object with "passed" and one object per group.
json parse_report(const Result& r) {
  const json report = json::parse(r.output, nullptr, false);
  EXPECT_TRUE(report.is_object()) << "not a JSON object: " << r.output;
  EXPECT_TRUE(report.is_object() && report.contains("groups") && report["groups"].is_array())
      << r.output;
  return report;
}

TEST(CheckParity, TinyFixturePassesInDoubleWithJson) {
  const Result r = run_cli_stdout("check-parity " + kTiny + " --precision double --json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const json report = parse_report(r);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report.at("passed"), true) << r.output;
  EXPECT_EQ(report.at("precision"), "double") << r.output;
  EXPECT_EQ(report.at("groups").size(), 11u) << r.output;
  for (const json& group : report.at("groups")) {
    EXPECT_TRUE(group.at("name").is_string()) << group.dump();
    EXPECT_TRUE(group.at("error").is_number()) << group.dump();
    EXPECT_EQ(group.at("passed"), true) << group.dump();
  }
}

// One gradient of the fixture changed by 1%: the double check must fail that group (exit 1).
TEST(CheckParity, PerturbedFixtureFails) {
  const std::filesystem::path copy =
      std::filesystem::temp_directory_path() / "oanet_check_parity_perturbed.h5";
  std::filesystem::copy_file(kTiny, copy, std::filesystem::copy_options::overwrite_existing);
  {
    Hdf5File file(copy.string(), Hdf5File::Mode::kReadWrite);
    const std::string name = "train/grads/weights_iter.0.output.weight";
    HostArray<double> grad = file.read<double>(name);
    grad.data[0] *= 1.01;
    file.write(name, grad.data.data(), grad.shape);
  }
  const Result r = run_cli("check-parity " + copy.string() + " --precision double");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("1 of 11 groups fail"), std::string::npos) << r.output;
  std::filesystem::remove(copy);
}

// Before the Vulkan network is wired in (or without a device) --device vulkan says so and exits 4;
// after, it prints the same table as the CPU.
TEST(CheckParity, VulkanEitherRunsOrSaysItIsUnavailable) {
  const Result r = run_cli("check-parity " + kTiny + " --device vulkan");
  if (r.exit_code == 4)
    EXPECT_NE(r.output.find("not available"), std::string::npos) << r.output;
  else
    EXPECT_NE(r.output.find("train/running_after"), std::string::npos) << r.output;
}

// The Vulkan network runs exact by default here (parity is what that mode is for), fast or exact
// on request; float, the CPU reference's, is a usage error there that says to use exact.
TEST(CheckParity, VulkanPrecisionModes) {
  const Result float_on_vulkan =
      run_cli("check-parity " + kTiny + " --device vulkan --precision float");
  EXPECT_EQ(float_on_vulkan.exit_code, 2) << float_on_vulkan.output;
  EXPECT_NE(float_on_vulkan.output.find("--precision: float is the CPU reference's; on Vulkan use "
                                        "exact"),
            std::string::npos)
      << float_on_vulkan.output;
  for (const auto& [flag, mode] : std::vector<std::pair<std::string, std::string>>{
           {"", "exact"}, {" --precision fast", "fast"}, {" --precision exact", "exact"}}) {
    const Result r = run_cli("check-parity " + kTiny + " --device vulkan" + flag);
    if (r.exit_code == 4) GTEST_SKIP() << r.output;
    EXPECT_NE(r.output.find("precision " + mode + ";"), std::string::npos) << flag << r.output;
    EXPECT_NE(r.output.find("train/running_after"), std::string::npos) << r.output;
  }
}

// Half mode (float16 maps) is judged by the float rule × 8192 and passes it; a device without
// float16 maps refuses it, saying what it lacks.
TEST(CheckParity, VulkanHalfModeHasItsOwnRule) {
  const Result r = run_cli("check-parity " + kTiny + " --device vulkan --precision half");
  if (r.exit_code == 4) GTEST_SKIP() << r.output;
  if (r.exit_code == 2) {
    EXPECT_NE(r.output.find("precision half needs"), std::string::npos) << r.output;
    return;
  }
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("precision half; tolerance 8192"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("all 11 groups pass"), std::string::npos) << r.output;
}

// --noise-floor adds each group's one-ulp floor: a column in the table, a number in the JSON.
TEST(CheckParity, NoiseFloorIsReported) {
  const Result table = run_cli("check-parity " + kTiny + " --noise-floor 1");
  EXPECT_EQ(table.exit_code, 0) << table.output;
  EXPECT_NE(table.output.find("1-ulp floor"), std::string::npos) << table.output;
  const Result r_json = run_cli_stdout("check-parity " + kTiny + " --noise-floor 1 --json");
  EXPECT_EQ(r_json.exit_code, 0) << r_json.output;
  const json report = parse_report(r_json);
  ASSERT_TRUE(report.is_object());
  for (const json& group : report.at("groups"))
    EXPECT_TRUE(group.at("one_ulp_floor").is_number()) << group.dump();
  EXPECT_EQ(run_cli("check-parity " + kTiny + " --noise-floor -1").exit_code, 2);
}

// --device cpu --precision fast: the fast CPU network, through the backend interface (no stage-0
// activations), judged by the float rule, which it meets on the tiny fixture.
TEST(CheckParity, FastCpuNetworkPassesTheTinyFixture) {
  const Result r = run_cli("check-parity " + kTiny + " --precision fast");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("device cpu, precision fast;"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train/running_after"), std::string::npos) << r.output;
}

TEST(CheckParity, ExitCodesForUsageAndInput) {
  EXPECT_EQ(run_cli("check-parity " + kTiny + " --device vulkan --precision double").exit_code,
            2);  // double is CPU only
  EXPECT_EQ(run_cli("check-parity " + kTiny + " --precision half").exit_code, 2);
  EXPECT_EQ(run_cli("check-parity " + kTiny + " --device cpu --precision exact").exit_code,
            2);  // exact and half are Vulkan modes
  EXPECT_EQ(run_cli("check-parity").exit_code, 2);  // missing fixture
  EXPECT_EQ(run_cli("check-parity /nonexistent/fixture.h5").exit_code, 3);
}

}  // namespace
}  // namespace oanet
