// The one place that turns a device name (auto | vulkan | cpu) and a precision name into a
// ModelBackend: the Vulkan network (layers/VulkanBackend, on the device OANET_DEVICE selects) in
// its fast, exact or half mode (layers/precision.h), the fast CPU network (host/cpu) or the CPU
// reference in float. The CLI and oanet::Matcher both build their backends here.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "backends/device_auto.h"
#include "host/core/config.h"
#include "host/core/model_api.h"
#include "host/parallel/communicator.h"
#include "layers/precision.h"

namespace oanet::backends {

inline const std::vector<std::string> kDeviceChoices = {"auto", "vulkan", "cpu"};

// Which backend runs the model. The errors name these fields as OptionError fields "device",
// "precision" and "threads" (the CLI's --device, --precision, --threads; MatcherOptions' device,
// precision).
struct DeviceChoice {
  std::string name = "auto";  // one of kDeviceChoices
  std::string precision;      // one of layers::precision_choices(); empty: the device's default
  int threads = 0;            // CPU threads of the CPU networks and OpenCV (0: every core)
  // auto picks any usable Vulkan device, CPU ones included (the demo, whose point is checking
  // the Vulkan network against the CPU reference).
  bool auto_prefers_vulkan = false;
  AutoShape auto_shape;  // the work auto times on a CPU Vulkan device (device_auto.h)
};

// Throws OptionError naming the field of |device| no backend runs (an unknown device, a precision
// that device has not), before anything is opened.
void check_device_choice(const DeviceChoice& device);

// Sets the CPU threads the CPU networks (OpenMP, Eigen; the fast network's OpenBLAS products split
// over OpenMP's) and OpenCV (SIFT, RANSAC) use; 0 leaves their defaults (every core).
void apply_thread_count(int threads);

struct BackendSelection {
  std::unique_ptr<ModelBackend> backend;
  std::string note;  // why this backend was chosen (printed by the commands)
};

// |device|: "cpu" → the fast CPU network, or with precision float the CPU reference; "vulkan" →
// the Vulkan network, or rt::DeviceUnavailable saying what is missing; "auto" → Vulkan on a GPU, or
// on the device OANET_DEVICE names; on a CPU Vulkan device (lavapipe, SwiftShader), whichever of it
// and the CPU network it falls back to (cpu_fallback) runs device.auto_shape faster, timed once and
// cached (backends/device_auto.h); that CPU network where there is no Vulkan device; with a note
// saying why (device.auto_prefers_vulkan: any usable Vulkan device). Anything else, or a precision
// the device cannot run, is an OptionError. Applies device.threads first.
BackendSelection make_backend(const DeviceChoice& device, const ModelConfig& config);

// The backend of a command that trains as ranks: make_backend with one rank; with more
// (docs/parallel.md), this rank's Vulkan network with its BatchNorm and gradients synchronized,
// behind a parallel::DataParallelBackend, on the device OANET_DEVICE names or, unset, visible
// device rank mod count. There device "cpu" is an OptionError (the CPU networks train as one
// process) and auto means Vulkan.
BackendSelection make_backend_for_ranks(const DeviceChoice& device, const ModelConfig& config,
                                        parallel::Communicator& ranks);

// The CPU reference (also the --compare-cpu partner of any backend).
std::unique_ptr<ModelBackend> make_cpu_backend(const ModelConfig& config);

// The CPU network of |precision|: the fast CPU network (host/cpu) for fast, the CPU reference for
// float; double, the parity check's scalar, is a PrecisionUnsupported.
std::unique_ptr<ModelBackend> make_cpu_network(const ModelConfig& config,
                                               layers::CpuPrecision precision);
// Its name in the notes: "fast CPU network" or "CPU reference".
std::string cpu_network_name(layers::CpuPrecision precision);
// The CPU network device auto weighs against, and falls back to from, the Vulkan mode
// |precision|: the CPU reference for exact (it rounds where the reference rounds), the fast CPU
// network for fast and half.
layers::CpuPrecision cpu_fallback(layers::Precision precision);

}  // namespace oanet::backends
