// The one place that turns `--device auto|vulkan|cpu` and `--precision` into a ModelBackend: the
// Vulkan network (layers/VulkanBackend, on the device OANET_DEVICE selects) in its fast or exact
// mode (layers/precision.h), the fast CPU network (host/cpu) or the CPU reference in float.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "host/core/config.h"
#include "host/core/model_api.h"
#include "host/parallel/communicator.h"
#include "layers/precision.h"
#include "tools/cli/device_auto.h"

namespace oanet::cli {

inline const std::vector<std::string> kDeviceChoices = {"auto", "vulkan", "cpu"};
// Vulkan: fast (its default), exact and half, "float" meaning exact (its name before 0.2.0); the
// CPU: fast (its default: the fast CPU network), float (the CPU reference), and double where a
// command computes in double (check-parity).
inline const std::vector<std::string> kPrecisionChoices = {"fast", "exact", "half", "float",
                                                           "double"};

// --device and --precision of the commands that run the model (tools/cli/shared_options.h).
struct DeviceChoice {
  std::string name = "auto";  // one of kDeviceChoices
  std::string precision;      // one of kPrecisionChoices; empty: the device's default
  int threads = 0;            // CPU threads of the CPU networks and OpenCV (0: every core)
  // auto picks any usable Vulkan device, CPU ones included (the demo, whose point is checking
  // the Vulkan network against the CPU reference).
  bool auto_prefers_vulkan = false;
  AutoShape auto_shape;  // the work auto times on a CPU Vulkan device (tools/cli/device_auto.h)
};

// Sets the CPU threads the CPU networks (OpenMP, Eigen; the fast network's OpenBLAS products split
// over OpenMP's) and OpenCV (SIFT, RANSAC) use; 0 leaves their defaults (every core).
void apply_thread_count(int threads);

// The Vulkan mode --precision |name| selects (empty: fast); a UsageError (exit 2) naming the
// combination for one Vulkan cannot run.
layers::Precision vulkan_precision(const std::string& name);

struct BackendSelection {
  std::unique_ptr<ModelBackend> backend;
  std::string note;  // why this backend was chosen (printed by the commands)
};

// |device|: "cpu" → the fast CPU network, or with --precision float the CPU reference; "vulkan"
// → the Vulkan network, or rt::DeviceUnavailable (exit code kExitNoDevice) saying what is
// missing; "auto" → Vulkan on a GPU, or on the device OANET_DEVICE names; on a CPU Vulkan device
// (lavapipe, SwiftShader), whichever of it and the CPU network (make_cpu_network) runs
// device.auto_shape faster, timed once and cached (tools/cli/device_auto.h); the CPU network
// where there is no Vulkan device; with a note saying why (device.auto_prefers_vulkan: any
// usable Vulkan device). Anything else, or a precision the device cannot run, is a UsageError.
// Applies device.threads first.
BackendSelection make_backend(const DeviceChoice& device, const ModelConfig& config);

// The backend of a command that trains as ranks: make_backend with one rank; with more
// (docs/parallel.md), this rank's Vulkan network with its BatchNorm and gradients synchronized,
// behind a parallel::DataParallelBackend, on the device OANET_DEVICE names or, unset, visible
// device rank mod count. There --device cpu is a UsageError (the CPU networks train as one
// process) and auto means Vulkan.
BackendSelection make_backend_for_ranks(const DeviceChoice& device, const ModelConfig& config,
                                        parallel::Communicator& ranks);

// The CPU reference (also the --compare-cpu partner of any backend).
std::unique_ptr<ModelBackend> make_cpu_backend(const ModelConfig& config);

// The CPU network that stands in for the Vulkan mode |precision|: the CPU reference for exact
// (it rounds where the reference rounds), the fast CPU network (host/cpu) for fast and half.
std::unique_ptr<ModelBackend> make_cpu_network(const ModelConfig& config,
                                               layers::Precision precision);
// Its name in the notes: "CPU reference" or "fast CPU network".
std::string cpu_network_name(layers::Precision precision);

}  // namespace oanet::cli
