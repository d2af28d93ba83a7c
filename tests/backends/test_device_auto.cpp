// --device auto (backends/device_auto.h): Vulkan on a GPU or the device OANET_DEVICE names; on a
// CPU Vulkan device, whichever of it and the fast CPU network (the CPU reference for exact) the
// cached timing says is faster.
// The timings are injected by rewriting the cache a first run wrote, so the choice must follow
// them both ways; an untrusted cache is ignored with a warning and timed again.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "backends/device_auto.h"
#include "tests/support/cli_run.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet {
namespace {

using nlohmann::json;

class DeviceAuto : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto devices = test::run_cli_stdout("devices --json");
    if (devices.exit_code == 4) GTEST_SKIP() << "no Vulkan device: auto is the CPU reference";
    ASSERT_EQ(devices.exit_code, 0) << devices.output;
    const json listed = json::parse(devices.output);
    best_is_cpu_ =
        listed.at("devices").at(listed.at("selected").get<std::size_t>()).at("type") == "CPU";
    std::filesystem::create_directories(dir_.str());
    const test::SyntheticViews v = test::synthetic_views(160, 120);
    ASSERT_TRUE(cv::imwrite(path("a.png"), v.image0));
    ASSERT_TRUE(cv::imwrite(path("b.png"), v.image1));
    test::write_tiny_checkpoint(path("model.h5"));
  }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  // oanet match with --device auto and the cache in the test's folder: the device it ran on.
  std::string matched_on(const std::string& env = "") {
    const auto r = test::run_cli_with_env(
        "OANET_CACHE_DIR=" + path("cache") + " " + env,
        "match " + path("a.png") + " " + path("b.png") + " --checkpoint " + path("model.h5") +
            " --features 100 --K0 150,150,80,60 --json " + path("m.json"));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    output_ = r.output;
    std::ifstream in(path("m.json"));
    return json::parse(in).at("device");
  }
  void set_timings(double vulkan_s, double cpu_s) {
    std::ifstream in(path("cache/device_choice.json"));
    json j = json::parse(in);
    for (auto& [key, entry] : j["entries"].items())
      entry = {{"vulkan_s", vulkan_s}, {"cpu_s", cpu_s}};
    std::ofstream(path("cache/device_choice.json")) << j.dump();
  }

  test::TempPath dir_{""};
  bool best_is_cpu_ = false;
  std::string output_;
};

TEST_F(DeviceAuto, ACpuVulkanDeviceIsChosenByTiming) {
  const std::string first = matched_on();
  if (!best_is_cpu_) {
    EXPECT_EQ(first.rfind("Vulkan on ", 0), 0u) << first;
    EXPECT_FALSE(std::filesystem::exists(path("cache/device_choice.json")));
    return;
  }
  EXPECT_NE(output_.find("device auto: timing B 1, N 500, an eval forward"), std::string::npos)
      << output_;
  std::ifstream in(path("cache/device_choice.json"));
  const json cached = json::parse(in);
  ASSERT_EQ(cached["entries"].size(), 1u);
  const json& measured = cached["entries"].begin().value();
  const bool vulkan = measured["vulkan_s"].get<double>() <= measured["cpu_s"].get<double>();
  EXPECT_EQ(first.rfind(vulkan ? "Vulkan on " : "fast CPU network", 0), 0u) << first << measured;

  set_timings(0.01, 1);  // Vulkan faster
  std::string chosen = matched_on();
  EXPECT_EQ(chosen.rfind("Vulkan on ", 0), 0u) << chosen;
  EXPECT_NE(chosen.find("0.01 s on"), std::string::npos) << chosen;
  EXPECT_EQ(output_.find("timing B 1"), std::string::npos) << "timed again:\n" << output_;
  set_timings(1, 0.01);  // the fast CPU network faster
  chosen = matched_on();
  EXPECT_EQ(chosen.rfind("fast CPU network in float (device auto: timed at", 0), 0u) << chosen;
  EXPECT_NE(chosen.find("0.01 s on the fast CPU network"), std::string::npos) << chosen;
  // A device the user names is used without timing.
  EXPECT_EQ(matched_on("OANET_DEVICE=0").rfind("Vulkan on ", 0), 0u);
}

TEST_F(DeviceAuto, AnUntrustedCacheIsTimedAgain) {
  if (!best_is_cpu_) GTEST_SKIP() << "a GPU is Vulkan without timing";
  matched_on();
  set_timings(-1, std::nan(""));
  matched_on();
  EXPECT_NE(output_.find("ignoring the device auto timings in " + path("cache/device_choice.json")),
            std::string::npos)
      << output_;
  std::ifstream in(path("cache/device_choice.json"));
  const json cached = json::parse(in);
  EXPECT_GT(cached["entries"].begin().value()["vulkan_s"].get<double>(), 0);
  std::ofstream(path("cache/device_choice.json")) << "{ not json";
  matched_on();
  EXPECT_NE(output_.find("not a device choice file"), std::string::npos) << output_;
}

TEST(DeviceAutoCache, TimingsRoundTripAndKeepOtherEntries) {
  test::TempPath file("device_choice.json");
  backends::write_auto_timings(file.str(), "a", {0.5, 1.5});
  backends::write_auto_timings(file.str(), "b", {2, 1});
  EXPECT_EQ(backends::read_auto_timings(file.str(), "a")->cpu_s, 1.5);
  EXPECT_EQ(backends::read_auto_timings(file.str(), "b")->vulkan_s, 2);
  EXPECT_FALSE(backends::read_auto_timings(file.str(), "c").has_value());
  EXPECT_TRUE(backends::vulkan_is_faster({0.5, 1.5}));
  EXPECT_TRUE(backends::vulkan_is_faster({1, 1}));
  EXPECT_FALSE(backends::vulkan_is_faster({2, 1}));
  const backends::AutoShape timed = backends::timed_shape({32, 2001, true});
  EXPECT_EQ(timed.batch, backends::kAutoMaxBatch);
  EXPECT_EQ(timed.points, 2500);
  EXPECT_TRUE(timed.training);
}

}  // namespace
}  // namespace oanet
