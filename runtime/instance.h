// The VkInstance, optionally with VK_LAYER_KHRONOS_validation plus synchronization validation
// (VK_EXT_validation_features) and a debug messenger that feeds a ValidationLog. Move-only RAII.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "runtime/validation_log.h"
#include "runtime/vulkan_api.h"

namespace oanet::rt {

class Instance {
 public:
  // Throws DeviceUnavailable when there is no loader or no driver. When |validation| is asked but
  // the layer is not installed, the instance is created without it and validation_active() is
  // false (the caller prints the note).
  explicit Instance(bool validation);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  VkInstance handle() const { return instance_; }
  std::uint32_t api_version() const { return api_version_; }
  bool validation_active() const { return messenger_ != VK_NULL_HANDLE; }
  ValidationLog& validation_log() { return *log_; }
  std::vector<VkPhysicalDevice> physical_devices() const;

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  std::uint32_t api_version_ = VK_API_VERSION_1_1;
  // Heap-allocated so that the messenger's user-data pointer stays valid.
  std::unique_ptr<ValidationLog> log_ = std::make_unique<ValidationLog>();
};

// True when VK_LAYER_KHRONOS_validation is installed (Debian package vulkan-validationlayers).
bool validation_layer_installed();

}  // namespace oanet::rt
