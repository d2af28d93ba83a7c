// backends/backend_factory.h and model_loading.h: a DeviceChoice no backend runs is an
// OptionError naming the field (the CLI turns the field into its flag, oanet::Matcher into a
// MatcherOptions field) before anything is opened; device cpu gives the fast CPU network, or
// the CPU reference with precision float; a loaded model carries the checkpoint's step and the
// filters its side channels need.
#include <gtest/gtest.h>

#include <string>

#include "backends/backend_factory.h"
#include "backends/model_loading.h"
#include "base/option_error.h"
#include "host/match/match_filters.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

using backends::DeviceChoice;

DeviceChoice choice(const std::string& name, const std::string& precision) {
  DeviceChoice d;
  d.name = name;
  d.precision = precision;
  return d;
}

// |device| is refused with an OptionError on |field| whose message has |part| and no flag.
void expect_refused(const DeviceChoice& device, const std::string& field, const std::string& part) {
  SCOPED_TRACE(device.name + " / " + device.precision);
  try {
    backends::check_device_choice(device);
    ADD_FAILURE() << "no OptionError";
  } catch (const OptionError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.field(), field);
    EXPECT_NE(what.find(part), std::string::npos) << what;
    EXPECT_EQ(what.find("--"), std::string::npos) << "a library message names a flag: " << what;
  }
}

TEST(BackendFactory, RefusesWhatNoBackendRunsNamingTheField) {
  expect_refused(choice("gpu", ""), "device", "must be auto, vulkan or cpu, got 'gpu'");
  expect_refused(choice("cpu", "exact"), "precision", "exact does not run on the CPU");
  expect_refused(choice("cpu", "half"), "precision", "half does not run on the CPU");
  expect_refused(choice("cpu", "double"), "precision", "double is the parity check's");
  expect_refused(choice("vulkan", "double"), "precision", "double does not run on Vulkan");
  expect_refused(choice("auto", "quarter"), "precision", "quarter");
  for (const char* device : {"auto", "vulkan"})
    for (const char* precision : {"", "fast", "exact", "half"})
      EXPECT_NO_THROW(backends::check_device_choice(choice(device, precision)));
  for (const char* precision : {"", "fast", "float"})
    EXPECT_NO_THROW(backends::check_device_choice(choice("cpu", precision)));
}

TEST(BackendFactory, DeviceCpuIsTheFastNetworkOrWithFloatTheCpuReference) {
  ModelConfig config;
  config.net_channels = 8;
  config.clusters = 4;
  config.net_depth = 4;
  const backends::BackendSelection fast = backends::make_backend(choice("cpu", ""), config);
  ASSERT_TRUE(fast.backend);
  EXPECT_EQ(fast.note, "fast CPU network in float (device cpu)");
  EXPECT_EQ(fast.backend->name(),
            backends::make_cpu_network(config, layers::CpuPrecision::kFast)->name());
  const backends::BackendSelection reference =
      backends::make_backend(choice("cpu", "float"), config);
  ASSERT_TRUE(reference.backend);
  EXPECT_EQ(reference.note, "CPU reference in float (device cpu)");
  EXPECT_EQ(reference.backend->name(), backends::make_cpu_backend(config)->name());
  EXPECT_NE(fast.backend->name(), reference.backend->name());
}

TEST(ModelLoading, LoadsTheCheckpointOnTheChosenBackendWithItsFilters) {
  TempPath path(".h5");
  write_tiny_checkpoint(path.str(), /*side_channels=*/1, /*use_ratio=*/2, /*use_mutual=*/0);
  const backends::LoadedModel m =
      backends::load_model(path.str(), choice("cpu", "float"), kFromCheckpoint, kFromCheckpoint);
  EXPECT_EQ(m.checkpoint, path.str());
  EXPECT_EQ(m.device, "CPU reference in float (device cpu)");
  ASSERT_TRUE(m.backend);
  EXPECT_EQ(m.filters.use_ratio, 2);
  EXPECT_EQ(m.filters.use_mutual, 0);
}

// The device is checked first: a bad one is named even when the checkpoint does not exist.
TEST(ModelLoading, ChecksTheDeviceBeforeReadingTheCheckpoint) {
  try {
    backends::load_model(std::string("/absent/model.h5"), choice("cpu", "half"), kFromCheckpoint,
                         kFromCheckpoint);
    ADD_FAILURE() << "no OptionError";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "precision") << e.what();
  }
}

}  // namespace
}  // namespace oanet::test
