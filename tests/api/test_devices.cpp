// oanet::devices_json() is the document `oanet devices --json` prints; without a usable Vulkan it
// is a MatcherDeviceError, as the command's exit code 4.
#include <gtest/gtest.h>
#include <oanet/devices.h>

#include <nlohmann/json.hpp>

#include "tests/support/cli_run.h"

namespace oanet::test {
namespace {

TEST(DevicesApi, IsTheDocumentOfOanetDevicesJson) {
  const CliResult cli = run_cli_stdout("devices --json");
  std::string api;
  try {
    api = devices_json();
  } catch (const MatcherDeviceError& e) {
    EXPECT_EQ(cli.exit_code, 4) << cli.output;
    GTEST_SKIP() << e.what();
  }
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_EQ(api, cli.output);
  const nlohmann::json j = nlohmann::json::parse(api);
  ASSERT_FALSE(j.at("devices").empty());
  EXPECT_TRUE(j.at("devices")[0].at("name").is_string());
  EXPECT_LT(j.at("selected").get<std::size_t>(), j.at("devices").size());
}

}  // namespace
}  // namespace oanet::test
