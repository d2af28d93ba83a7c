#include "oanet/devices.h"

#include "runtime/errors.h"
#include "tools/cli/devices_json.h"

namespace oanet {

std::string devices_json() {
  try {
    return cli::devices_json();
  } catch (const rt::VulkanError& e) {
    throw MatcherDeviceError(std::string("no usable Vulkan device: ") + e.what());
  }
}

}  // namespace oanet
