#include "backends/backend_factory.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>
#include <opencv2/core/utility.hpp>

#include "backends/device_auto.h"
#include "base/option_error.h"
#include "host/parallel/data_parallel_backend.h"
#include "host/reference/cpu_backend.h"
#include "layers/vulkan_backend.h"
#include "runtime/device_info.h"
#include "runtime/errors.h"

namespace oanet::backends {
namespace {

// Throws rt::DeviceUnavailable (no loader, driver or device; OANET_DEVICE matched nothing).
std::unique_ptr<ModelBackend> make_vulkan_backend(const ModelConfig& config,
                                                  layers::Precision precision,
                                                  parallel::Communicator* ranks = nullptr) {
  layers::NetworkOptions options;
  options.precision = precision;
  options.ranks = ranks;
  return std::make_unique<layers::VulkanBackend>(config, options);
}

// The CPU reference as a model backend computes in float; double is the parity check's.
void check_cpu_precision(const std::string& precision) {
  if (layers::cpu_precision(precision) != layers::CpuPrecision::kFloat)
    throw layers::PrecisionUnsupported(
        precision + " is the parity check's; the CPU reference as a model backend computes in " +
        layers::precision_name(layers::CpuPrecision::kFloat));
}

void check_device_name(const std::string& name) {
  if (std::find(kDeviceChoices.begin(), kDeviceChoices.end(), name) == kDeviceChoices.end())
    throw OptionError("device", "must be auto, vulkan or cpu, got '" + name + "'");
}

std::string vulkan_note(const ModelBackend& backend, layers::Precision precision,
                        const std::string& why) {
  return "Vulkan on " + backend.name() + ", precision " + layers::precision_name(precision) + " (" +
         why + ")";
}

}  // namespace

void check_device_choice(const DeviceChoice& device) {
  check_device_name(device.name);
  if (device.name == "cpu")
    check_cpu_precision(device.precision);
  else
    layers::vulkan_precision(device.precision);
}

void apply_thread_count(int threads) {
  if (threads <= 0) return;
  omp_set_num_threads(threads);
  Eigen::setNbThreads(threads);
  cv::setNumThreads(threads);
}

std::unique_ptr<ModelBackend> make_cpu_backend(const ModelConfig& config) {
  return std::make_unique<reference::CpuBackend>(config);
}

BackendSelection make_backend(const DeviceChoice& device, const ModelConfig& config) {
  check_device_choice(device);
  apply_thread_count(device.threads);
  BackendSelection selection;
  if (device.name == "cpu") {
    selection.backend = make_cpu_backend(config);
    selection.note = "CPU reference in float (device cpu)";
    return selection;
  }
  const layers::Precision precision = layers::vulkan_precision(device.precision);
  if (device.name == "vulkan") {
    selection.backend = make_vulkan_backend(config, precision);
    selection.note = vulkan_note(*selection.backend, precision, "device vulkan");
    return selection;
  }
  try {  // auto
    AutoDecision d;
    if (!device.auto_prefers_vulkan) d = decide_auto_device(config, precision, device.auto_shape);
    if (!d.vulkan) {
      selection.backend = make_cpu_backend(config);
      selection.note = "CPU reference in float (device auto: " + d.why + ")";
      return selection;
    }
    selection.backend = d.backend ? std::move(d.backend) : make_vulkan_backend(config, precision);
    selection.note = vulkan_note(*selection.backend, precision,
                                 d.why.empty() ? "device auto" : "device auto: " + d.why);
  } catch (const rt::DeviceUnavailable& e) {
    selection.backend = make_cpu_backend(config);
    selection.note = std::string("CPU reference in float (device auto: ") + e.what() + ")";
  }
  return selection;
}

BackendSelection make_backend_for_ranks(const DeviceChoice& device, const ModelConfig& config,
                                        parallel::Communicator& ranks) {
  if (ranks.size() == 1) return make_backend(device, config);
  check_device_name(device.name);
  if (device.name == "cpu")
    throw OptionError("device",
                      "cpu: data-parallel training runs on Vulkan devices; the CPU "
                      "reference trains as one process (run it without mpirun)");
  apply_thread_count(device.threads);
  const layers::Precision precision = layers::vulkan_precision(device.precision);
  const char* chosen = std::getenv("OANET_DEVICE");
  if (!chosen || !*chosen) {  // round-robin: the context reads OANET_DEVICE
    const std::size_t visible = rt::list_devices().size();  // none: throws DeviceUnavailable
    if (visible > 0) setenv("OANET_DEVICE", std::to_string(ranks.rank() % visible).c_str(), 1);
  }
  BackendSelection selection;
  selection.backend = std::make_unique<parallel::DataParallelBackend>(
      make_vulkan_backend(config, precision, &ranks), ranks);
  selection.note = "rank " + std::to_string(ranks.rank()) + " of " + std::to_string(ranks.size()) +
                   ": " + vulkan_note(*selection.backend, precision, "data-parallel");
  return selection;
}

}  // namespace oanet::backends
