#include "tools/cli/backend_factory.h"

#include "host/reference/cpu_backend.h"
#include "layers/vulkan_backend.h"
#include "runtime/errors.h"
#include "tools/cli/exit_codes.h"

namespace oanet::cli {
namespace {

// Throws rt::DeviceUnavailable (no loader, driver or device; OANET_DEVICE matched nothing).
std::unique_ptr<ModelBackend> make_vulkan_backend(const ModelConfig& config) {
  return std::make_unique<layers::VulkanBackend>(config);
}

}  // namespace

std::unique_ptr<ModelBackend> make_cpu_backend(const ModelConfig& config) {
  return std::make_unique<reference::CpuBackend>(config);
}

BackendSelection make_backend(const std::string& device, const ModelConfig& config) {
  BackendSelection selection;
  if (device == "cpu") {
    selection.backend = make_cpu_backend(config);
    selection.note = "CPU reference (--device cpu)";
  } else if (device == "vulkan") {
    selection.backend = make_vulkan_backend(config);
    selection.note = "Vulkan on " + selection.backend->name() + " (--device vulkan)";
  } else if (device == "auto") {
    try {
      selection.backend = make_vulkan_backend(config);
      selection.note = "Vulkan on " + selection.backend->name() + " (--device auto)";
    } catch (const rt::DeviceUnavailable& e) {
      selection.backend = make_cpu_backend(config);
      selection.note = std::string("CPU reference (--device auto: ") + e.what() + ")";
    }
  } else {
    throw UsageError("--device must be auto, vulkan or cpu, got '" + device + "'");
  }
  return selection;
}

}  // namespace oanet::cli
