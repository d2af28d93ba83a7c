// --device auto: Vulkan on a GPU or the device OANET_DEVICE names, the CPU reference when the
// only Vulkan device is a CPU one (the rule of docs/training.md, measured in docs/PERFORMANCE.md).
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/cli_run.h"
#include "tests/support/temp_path.h"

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
    const auto synth = test::run_cli("synth " + data_.str() + " --pairs 4 --points 48");
    ASSERT_EQ(synth.exit_code, 0) << synth.output;
  }
  std::string train(const std::string& env) {
    const auto r = test::run_cli_with_env(env, "train --data " + data_.str() + " --val " +
                                                   data_.str() + " --out " + out_.str() +
                                                   " --net_channels 8 --clusters 4 --net_depth 4"
                                                   " --train_iter 1 --train_batch_size 2");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.output;
  }
  test::TempPath data_{"data.h5"}, out_{"run"};
  bool best_is_cpu_ = false;
};

TEST_F(DeviceAuto, CpuVulkanDeviceGivesTheCpuReferenceUnlessNamed) {
  const std::string chosen = train("");
  if (best_is_cpu_) {
    EXPECT_NE(chosen.find("training on CPU reference in float (--device auto: the only Vulkan "
                          "device"),
              std::string::npos)
        << chosen;
  } else {
    EXPECT_NE(chosen.find("training on Vulkan"), std::string::npos) << chosen;
  }
  const std::string named = train("OANET_DEVICE=0");
  EXPECT_NE(named.find("training on Vulkan"), std::string::npos) << named;
}

}  // namespace
}  // namespace oanet
