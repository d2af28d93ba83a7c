// Errors thrown by the runtime. All derive from oanet::Error (base/error.h, header only), so a
// caller that does not care catches one type; the CLI catches DeviceUnavailable first and exits
// with kExitNoDevice.
#pragma once
#include <string>

#include "base/error.h"
#include "runtime/vulkan_api.h"

namespace oanet::rt {

// A Vulkan call failed (the message names the call and the VkResult).
class VulkanError : public oanet::Error {
 public:
  using oanet::Error::Error;
};

// No usable Vulkan: no loader, no driver, no device, or OANET_DEVICE matched nothing. The message
// says what is missing and which Debian package provides it.
class DeviceUnavailable : public VulkanError {
 public:
  using VulkanError::VulkanError;
};

// The device was lost (VK_ERROR_DEVICE_LOST): nothing more can run on this Context. Unavailable
// from then on, so the CLI exits as for a missing device.
class DeviceLost : public DeviceUnavailable {
 public:
  using DeviceUnavailable::DeviceUnavailable;
};

// A device memory allocation failed; the message names the size and the heap.
class OutOfDeviceMemory : public VulkanError {
 public:
  using VulkanError::VulkanError;
};

const char* vk_result_name(VkResult result);

// Throws VulkanError("<what>: <VkResult>") unless |result| is VK_SUCCESS.
void vk_check(VkResult result, const char* what);

}  // namespace oanet::rt
