// Device selection: type preference, OANET_DEVICE by index and by name, clear errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "runtime/context.h"
#include "runtime/device_info.h"
#include "runtime/errors.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

rt::DeviceInfo fake(std::uint32_t index, const char* name, VkPhysicalDeviceType type) {
  rt::DeviceInfo d;
  d.index = index;
  d.name = name;
  d.type = type;
  return d;
}

const std::vector<rt::DeviceInfo> kDevices = {
    fake(0, "llvmpipe (LLVM 15)", VK_PHYSICAL_DEVICE_TYPE_CPU),
    fake(1, "Intel UHD 630", VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU),
    fake(2, "NVIDIA GeForce RTX 3080", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU),
    fake(3, "Virtio GPU", VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU),
};

TEST(DeviceSelectionTest, PrefersDiscreteThenIntegratedThenVirtualThenCpu) {
  EXPECT_EQ(rt::select_device(kDevices, ""), 2u);
  EXPECT_EQ(rt::select_device({kDevices[0], kDevices[1], kDevices[3]}, ""), 1u);
  EXPECT_EQ(rt::select_device({kDevices[0], kDevices[3]}, ""), 1u);
  EXPECT_EQ(rt::select_device({kDevices[0]}, ""), 0u);
}

TEST(DeviceSelectionTest, SelectorByIndexOrCaseInsensitiveNameSubstring) {
  EXPECT_EQ(rt::select_device(kDevices, "0"), 0u);
  EXPECT_EQ(rt::select_device(kDevices, "3"), 3u);
  EXPECT_EQ(rt::select_device(kDevices, "LLVMpipe"), 0u);
  EXPECT_EQ(rt::select_device(kDevices, "uhd"), 1u);
}

TEST(DeviceSelectionTest, UnmatchedSelectorListsTheDevices) {
  try {
    rt::select_device(kDevices, "radeon");
    FAIL();
  } catch (const rt::DeviceUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("OANET_DEVICE=radeon"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("NVIDIA GeForce RTX 3080"), std::string::npos);
  }
  EXPECT_THROW(rt::select_device(kDevices, "7"), rt::DeviceUnavailable);
}

// An index past size_t was std::stoul's out_of_range: "internal error: stoul", exit code 1.
TEST(DeviceSelectionTest, IndexPastAnyIntegerMatchesNoDevice) {
  try {
    rt::select_device(kDevices, "99999999999999999999");
    FAIL();
  } catch (const rt::DeviceUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("OANET_DEVICE=99999999999999999999 matches no Vulkan "
                                         "device"),
              std::string::npos)
        << e.what();
  }
}

TEST(DeviceSelectionTest, NoDeviceNamesTheDebianPackage) {
  try {
    rt::select_device({}, "");
    FAIL();
  } catch (const rt::DeviceUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("mesa-vulkan-drivers"), std::string::npos);
  }
}

// Sets an environment variable for one scope and restores it after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

// With no driver visible to the loader, creating a context is a DeviceUnavailable error that names
// the Debian package (the CLI turns it into exit code 4).
TEST(DeviceSelectionTest, NoDriverIsDeviceUnavailableNamingThePackage) {
  const ScopedEnv icd("VK_ICD_FILENAMES", "/nonexistent/oanet_no_driver.json");
  const ScopedEnv driver("VK_DRIVER_FILES", "/nonexistent/oanet_no_driver.json");
  try {
    rt::Context context(rt::ContextOptions{});
    ADD_FAILURE() << "a context was created without any driver";
  } catch (const rt::DeviceUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("mesa-vulkan-drivers"), std::string::npos) << e.what();
  }
}

class DeviceInfoTest : public VulkanTest {};

TEST_F(DeviceInfoTest, ListsThisMachinesDevicesWithTheirLimits) {
  const auto devices = rt::list_devices();
  ASSERT_FALSE(devices.empty());
  bool found = false;
  for (const auto& d : devices) {
    EXPECT_GT(d.max_workgroup_invocations, 0u) << d.name;
    EXPECT_GE(d.max_push_constants_bytes, 128u) << d.name;  // the Vulkan minimum
    EXPECT_FALSE(d.heaps.empty()) << d.name;
    found = found || d.name == ctx().device().name;
  }
  EXPECT_TRUE(found) << "the context's device is in the list";
  EXPECT_GT(ctx().device().subgroup_size, 0u);
}

}  // namespace
}  // namespace oanet::test
