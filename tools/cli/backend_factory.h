// The one place that turns `--device auto|vulkan|cpu` into a ModelBackend: the Vulkan network
// (layers/VulkanBackend, on the device OANET_DEVICE selects) or the CPU reference.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "host/core/config.h"
#include "host/core/model_api.h"

namespace oanet::cli {

inline const std::vector<std::string> kDeviceChoices = {"auto", "vulkan", "cpu"};

// --device of the commands that run the model (tools/cli/shared_options.h).
struct DeviceChoice {
  std::string name = "auto";  // one of kDeviceChoices
};

struct BackendSelection {
  std::unique_ptr<ModelBackend> backend;
  std::string note;  // why this backend was chosen (printed by the commands)
};

// |device|: "cpu" → the CPU reference; "vulkan" → the Vulkan network, or rt::DeviceUnavailable
// (exit code kExitNoDevice) saying what is missing; "auto" → Vulkan when it is usable, else the
// CPU reference with a note saying why. Anything else is a UsageError.
BackendSelection make_backend(const std::string& device, const ModelConfig& config);

// The CPU reference (also the --compare-cpu partner of any backend).
std::unique_ptr<ModelBackend> make_cpu_backend(const ModelConfig& config);

}  // namespace oanet::cli
