#include "runtime/errors.h"

namespace oanet::rt {

const char* vk_result_name(VkResult result) {
  switch (result) {
#define OANET_RESULT_CASE(r) \
  case r:                    \
    return #r;
    OANET_RESULT_CASE(VK_SUCCESS)
    OANET_RESULT_CASE(VK_NOT_READY)
    OANET_RESULT_CASE(VK_TIMEOUT)
    OANET_RESULT_CASE(VK_INCOMPLETE)
    OANET_RESULT_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    OANET_RESULT_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    OANET_RESULT_CASE(VK_ERROR_INITIALIZATION_FAILED)
    OANET_RESULT_CASE(VK_ERROR_DEVICE_LOST)
    OANET_RESULT_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    OANET_RESULT_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    OANET_RESULT_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    OANET_RESULT_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    OANET_RESULT_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    OANET_RESULT_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    OANET_RESULT_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    OANET_RESULT_CASE(VK_ERROR_FRAGMENTED_POOL)
    OANET_RESULT_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
#undef OANET_RESULT_CASE
    default:
      return "VkResult(unknown)";
  }
}

void vk_check(VkResult result, const char* what) {
  if (result == VK_SUCCESS) return;
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER || result == VK_ERROR_INITIALIZATION_FAILED)
    throw DeviceUnavailable(detail::concat(what, " failed with ", vk_result_name(result),
                                           "; is a Vulkan driver installed? (Debian package "
                                           "mesa-vulkan-drivers provides lavapipe)"));
  if (result == VK_ERROR_DEVICE_LOST)
    throw DeviceLost(detail::concat(what, " failed with VK_ERROR_DEVICE_LOST: the device was lost "
                                          "(a driver reset, a hang, or the GPU went away)"));
  throw VulkanError(detail::concat(what, " failed with ", vk_result_name(result)));
}

}  // namespace oanet::rt
