// `oanet tune` and the tuned matmul in `oanet devices`, end to end through the binary, on a cache
// folder of the test's own (OANET_CACHE_DIR): before tuning devices reports none, tune measures
// and writes the cache, devices then reports the same choice, and a corrupt cache is replaced.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/cli_run.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using nlohmann::json;

// Small products, so that tuning takes a fraction of a second on lavapipe.
const std::string kTune = "tune --json --net_channels 16 --clusters 8 --points 64";

class TuneCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(folder_.str());
    setenv("OANET_CACHE_DIR", folder_.str().c_str(), 1);
  }
  void TearDown() override { unsetenv("OANET_CACHE_DIR"); }
  // The selected device of `oanet devices --json`.
  json selected_device() {
    const auto r = test::run_cli_stdout("devices --json");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const json devices = json::parse(r.output);
    return devices.at("devices").at(devices.at("selected").get<std::size_t>());
  }
  json selected_tuning() { return selected_device().at("matmul_tuned"); }
  std::string cache_file() const { return folder_.str() + "/matmul_tuning.json"; }
  test::TempPath folder_{"cache"};
};

TEST_F(TuneCli, TuneWritesTheChoiceThatDevicesShows) {
  const auto devices = test::run_cli("devices");
  if (devices.exit_code == 4) GTEST_SKIP() << devices.output;
  EXPECT_NE(devices.output.find("not tuned yet"), std::string::npos) << devices.output;
  EXPECT_TRUE(selected_tuning().is_null());
  const auto r = test::run_cli_stdout(kTune);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json report = json::parse(r.output);
  ASSERT_TRUE(report.at("chosen").is_string()) << r.output;
  EXPECT_EQ(report.at("shapes").size(), 4u) << r.output;
  ASSERT_FALSE(report.at("candidates").empty()) << r.output;
  bool texel_candidate = false;
  for (const json& c : report.at("candidates")) {
    EXPECT_EQ(c.at("gflops").size(), 4u) << c.dump();
    texel_candidate |= c.dump().find("texel operands") != std::string::npos;
  }
  // Where the device reads texel buffers, texel operands are among the candidates.
  EXPECT_EQ(texel_candidate, selected_device().at("max_texel_buffer_quads").get<long>() > 0)
      << r.output;
  // Half mode's forward product both ways, on the two A·B shapes, where the device has cooperative-
  // matrix fragments (and float16 maps); nothing timed elsewhere.
  const json device = selected_device();
  const bool cooperative =
      !device.at("cooperative_matrix").is_null() && device.at("precision_half").get<bool>();
  ASSERT_EQ(report.at("float16_products").size(), cooperative ? 2u : 0u) << r.output;
  for (const json& c : report.at("float16_products"))
    EXPECT_EQ(c.at("gflops").size(), 2u) << c.dump();
  EXPECT_TRUE(std::filesystem::exists(cache_file()));
  EXPECT_EQ(selected_tuning(), report.at("chosen"));
}

TEST_F(TuneCli, CorruptCacheIsReplacedWithAWarning) {
  if (test::run_cli("devices").exit_code == 4) GTEST_SKIP() << "no Vulkan device";
  std::ofstream(cache_file()) << "{ not json";
  const auto devices = test::run_cli("devices");
  EXPECT_EQ(devices.exit_code, 0) << devices.output;
  EXPECT_NE(devices.output.find("not tuned yet"), std::string::npos) << devices.output;
  EXPECT_NE(devices.output.find("ignoring the matmul tuning cache"), std::string::npos)
      << devices.output;
  const auto r = test::run_cli(kTune);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(selected_tuning().is_string());
}

// Each cache that once stopped every Vulkan command (docs/reliability.md): `devices` warns and goes
// on, and `tune` replaces it with a good one.
TEST_F(TuneCli, TuneRepairsEveryBrokenCache) {
  if (test::run_cli("devices").exit_code == 4) GTEST_SKIP() << "no Vulkan device";
  ASSERT_EQ(test::run_cli(kTune).exit_code, 0);
  std::ifstream in(cache_file());
  const json good = json::parse(in);
  const auto write = [&](const json& j) { std::ofstream(cache_file()) << j.dump(); };
  const std::vector<std::pair<std::string, std::function<void()>>> breakages = {
      {"a tile of -16",
       [&] {
         json j = good;
         j["devices"][0]["choice"]["overall"]["tm"] = -16;
         write(j);
       }},
      {"a tile of 4096",
       [&] {
         json j = good;
         j["devices"][0]["choice"]["overall"]["tn"] = 4096;
         write(j);
       }},
      {"format \"other\"",
       [&] {
         json j = good;
         j["format"] = "other";
         write(j);
       }},
      {"a FIFO", [&] { ASSERT_EQ(mkfifo(cache_file().c_str(), 0600), 0); }},
      {"a link to /dev/zero", [&] { std::filesystem::create_symlink("/dev/zero", cache_file()); }},
  };
  for (const auto& [name, make] : breakages) {
    SCOPED_TRACE(name);
    std::filesystem::remove(cache_file());
    make();
    const auto devices = test::run_cli("devices");
    EXPECT_EQ(devices.exit_code, 0) << devices.output;
    EXPECT_NE(devices.output.find("ignoring the matmul tuning cache"), std::string::npos)
        << devices.output;
    const auto r = test::run_cli(kTune);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(std::filesystem::is_regular_file(std::filesystem::symlink_status(cache_file())));
    EXPECT_TRUE(selected_tuning().is_string());
  }
}

TEST(TuneCliUsage, BadOptionsAreUsageErrors) {
  EXPECT_EQ(test::run_cli("tune --points 0").exit_code, 2);
  EXPECT_EQ(test::run_cli("tune --net_channels x").exit_code, 2);
}

}  // namespace
}  // namespace oanet
