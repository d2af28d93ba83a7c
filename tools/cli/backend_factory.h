// The one place that turns `--device auto|vulkan|cpu` and `--precision` into a ModelBackend: the
// Vulkan network (layers/VulkanBackend, on the device OANET_DEVICE selects) in its fast or exact
// mode (layers/precision.h), or the CPU reference in float.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "host/core/config.h"
#include "host/core/model_api.h"
#include "layers/precision.h"

namespace oanet::cli {

inline const std::vector<std::string> kDeviceChoices = {"auto", "vulkan", "cpu"};
// Vulkan: fast (its default) and exact, "float" meaning exact (its name before 0.2.0); the CPU
// reference: float (its default), and double where a command computes in double (check-parity).
inline const std::vector<std::string> kPrecisionChoices = {"fast", "exact", "float", "double"};

// --device and --precision of the commands that run the model (tools/cli/shared_options.h).
struct DeviceChoice {
  std::string name = "auto";  // one of kDeviceChoices
  std::string precision;      // one of kPrecisionChoices; empty: the device's default
};

// The Vulkan mode --precision |name| selects (empty: fast); a UsageError (exit 2) naming the
// combination for one Vulkan cannot run.
layers::Precision vulkan_precision(const std::string& name);

struct BackendSelection {
  std::unique_ptr<ModelBackend> backend;
  std::string note;  // why this backend was chosen (printed by the commands)
};

// |device|: "cpu" → the CPU reference; "vulkan" → the Vulkan network, or rt::DeviceUnavailable
// (exit code kExitNoDevice) saying what is missing; "auto" → Vulkan when it is usable, else the
// CPU reference with a note saying why. Anything else, or a precision the device cannot run, is a
// UsageError.
BackendSelection make_backend(const DeviceChoice& device, const ModelConfig& config);

// The CPU reference (also the --compare-cpu partner of any backend).
std::unique_ptr<ModelBackend> make_cpu_backend(const ModelConfig& config);

}  // namespace oanet::cli
