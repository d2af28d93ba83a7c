#include "backends/backend_factory.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>
#include <opencv2/core/utility.hpp>

#include "backends/device_auto.h"
#include "base/option_error.h"
#include "host/cpu/fast_cpu_backend.h"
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

// The CPU networks as model backends compute in float; double is the parity check's.
layers::CpuPrecision cpu_model_precision(const std::string& precision) {
  const layers::CpuPrecision p = layers::cpu_precision(precision);
  if (p == layers::CpuPrecision::kDouble)
    throw layers::PrecisionUnsupported(
        precision +
        " is the parity check's; the CPU networks as model backends compute in float (" +
        layers::precision_name(layers::CpuPrecision::kFast) + ": the fast CPU network, " +
        layers::precision_name(layers::CpuPrecision::kFloat) + ": the CPU reference)");
  return p;
}

BackendSelection cpu_selection(const ModelConfig& config, layers::CpuPrecision precision,
                               const std::string& why) {
  BackendSelection selection;
  selection.backend = make_cpu_network(config, precision);
  selection.note = cpu_network_name(precision) + " in float (" + why + ")";
  return selection;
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
    cpu_model_precision(device.precision);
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

std::unique_ptr<ModelBackend> make_cpu_network(const ModelConfig& config,
                                               layers::CpuPrecision precision) {
  if (precision == layers::CpuPrecision::kFloat) return make_cpu_backend(config);
  if (precision == layers::CpuPrecision::kFast)
    return std::make_unique<cpu::FastCpuBackend>(config);
  throw layers::PrecisionUnsupported("double is the parity check's; no CPU model backend runs it");
}

std::string cpu_network_name(layers::CpuPrecision precision) {
  return precision == layers::CpuPrecision::kFloat ? "CPU reference" : "fast CPU network";
}

layers::CpuPrecision cpu_fallback(layers::Precision precision) {
  return precision == layers::Precision::kExact ? layers::CpuPrecision::kFloat
                                                : layers::CpuPrecision::kFast;
}

BackendSelection make_backend(const DeviceChoice& device, const ModelConfig& config) {
  check_device_choice(device);
  apply_thread_count(device.threads);
  if (device.name == "cpu")
    return cpu_selection(config, cpu_model_precision(device.precision), "device cpu");
  BackendSelection selection;
  const layers::Precision precision = layers::vulkan_precision(device.precision);
  if (device.name == "vulkan") {
    selection.backend = make_vulkan_backend(config, precision);
    selection.note = vulkan_note(*selection.backend, precision, "device vulkan");
    return selection;
  }
  try {  // auto
    AutoDecision d;
    if (!device.auto_prefers_vulkan) d = decide_auto_device(config, precision, device.auto_shape);
    if (!d.vulkan) return cpu_selection(config, cpu_fallback(precision), "device auto: " + d.why);
    selection.backend = d.backend ? std::move(d.backend) : make_vulkan_backend(config, precision);
    selection.note = vulkan_note(*selection.backend, precision,
                                 d.why.empty() ? "device auto" : "device auto: " + d.why);
  } catch (const rt::DeviceUnavailable& e) {
    return cpu_selection(config, cpu_fallback(precision), std::string("device auto: ") + e.what());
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
                      "networks train as one process (run it without mpirun)");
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
