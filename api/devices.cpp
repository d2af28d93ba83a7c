#include "oanet/devices.h"

#include "backends/devices_json.h"
#include "runtime/errors.h"

namespace oanet {

std::string devices_json() {
  try {
    return backends::devices_json();
  } catch (const rt::VulkanError& e) {
    throw MatcherDeviceError(std::string("no usable Vulkan device: ") + e.what());
  }
}

}  // namespace oanet
