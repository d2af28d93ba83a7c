#include "tools/cli/backend_factory.h"

#include <omp.h>

#include <Eigen/Core>
#include <cstdlib>
#include <opencv2/core/utility.hpp>

#include "host/cpu/fast_cpu_backend.h"
#include "host/parallel/data_parallel_backend.h"
#include "host/reference/cpu_backend.h"
#include "layers/vulkan_backend.h"
#include "runtime/device_info.h"
#include "runtime/errors.h"
#include "tools/cli/device_auto.h"
#include "tools/cli/exit_codes.h"

namespace oanet::cli {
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

// --device cpu of train, eval and demo: fast (its default, the fast CPU network) or float (the
// CPU reference); both compute in float. Returns the Vulkan mode each stands in for.
layers::Precision cpu_precision(const std::string& precision) {
  if (precision.empty() || precision == "fast") return layers::Precision::kFast;
  if (precision == "float") return layers::Precision::kExact;
  throw UsageError("--precision " + precision +
                   " does not run on the CPU (--device cpu runs fast, its default: the fast CPU "
                   "network, or float: the CPU reference); exact and half are Vulkan modes");
}

BackendSelection cpu_selection(const ModelConfig& config, layers::Precision precision,
                               const std::string& why) {
  BackendSelection selection;
  selection.backend = make_cpu_network(config, precision);
  selection.note = cpu_network_name(precision) + " in float (" + why + ")";
  return selection;
}

std::string vulkan_note(const ModelBackend& backend, layers::Precision precision,
                        const std::string& why) {
  return "Vulkan on " + backend.name() + ", precision " + layers::precision_name(precision) +
         " (" + why + ")";
}

}  // namespace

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
                                               layers::Precision precision) {
  if (precision == layers::Precision::kExact) return make_cpu_backend(config);
  return std::make_unique<cpu::FastCpuBackend>(config);
}

std::string cpu_network_name(layers::Precision precision) {
  return precision == layers::Precision::kExact ? "CPU reference" : "fast CPU network";
}

layers::Precision vulkan_precision(const std::string& name) {
  if (name.empty() || name == "fast") return layers::Precision::kFast;
  if (name == "exact" || name == "float") return layers::Precision::kExact;
  if (name == "half") return layers::Precision::kHalf;
  throw UsageError("--precision " + name +
                   " does not run on Vulkan (its modes are fast, exact and half; double is the "
                   "CPU reference's, in check-parity)");
}

BackendSelection make_backend(const DeviceChoice& device, const ModelConfig& config) {
  apply_thread_count(device.threads);
  BackendSelection selection;
  if (device.name == "cpu") {
    return cpu_selection(config, cpu_precision(device.precision), "--device cpu");
  } else if (device.name == "vulkan") {
    const layers::Precision precision = vulkan_precision(device.precision);
    selection.backend = make_vulkan_backend(config, precision);
    selection.note = vulkan_note(*selection.backend, precision, "--device vulkan");
  } else if (device.name == "auto") {
    const layers::Precision precision = vulkan_precision(device.precision);
    try {
      AutoDecision d;
      if (!device.auto_prefers_vulkan) d = decide_auto_device(config, precision, device.auto_shape);
      if (!d.vulkan) return cpu_selection(config, precision, "--device auto: " + d.why);
      selection.backend = d.backend ? std::move(d.backend) : make_vulkan_backend(config, precision);
      selection.note = vulkan_note(*selection.backend, precision,
                                   d.why.empty() ? "--device auto" : "--device auto: " + d.why);
    } catch (const rt::DeviceUnavailable& e) {
      return cpu_selection(config, precision, std::string("--device auto: ") + e.what());
    }
  } else {
    throw UsageError("--device must be auto, vulkan or cpu, got '" + device.name + "'");
  }
  return selection;
}

BackendSelection make_backend_for_ranks(const DeviceChoice& device, const ModelConfig& config,
                                        parallel::Communicator& ranks) {
  if (ranks.size() == 1) return make_backend(device, config);
  if (device.name == "cpu")
    throw UsageError("--device cpu: data-parallel training runs on Vulkan devices; the CPU "
                     "networks train as one process (run it without mpirun)");
  if (device.name != "auto" && device.name != "vulkan")
    throw UsageError("--device must be auto, vulkan or cpu, got '" + device.name + "'");
  apply_thread_count(device.threads);
  const layers::Precision precision = vulkan_precision(device.precision);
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

}  // namespace oanet::cli
