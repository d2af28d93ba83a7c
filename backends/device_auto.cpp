#include "backends/device_auto.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "backends/backend_factory.h"
#include "backends/bench_inputs.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "base/version.h"
#include "host/train/parameter_init.h"
#include "layers/vulkan_backend.h"
#include "runtime/matmul_tuning_cache.h"

namespace oanet::backends {
namespace {

constexpr const char* kFormat = "oanet-vk device choice";
constexpr int kVersion = 1;

// The timed batch: bench_batch's points with the model's side channels and, in fundamental
// mode, identity frames (the training loss takes F back to E through them).
Batch timing_batch(const ModelConfig& config, const AutoShape& s) {
  Batch b = bench_batch(s.batch, s.points, 7);
  b.side_channels = config.side_channels;
  b.sides.assign(static_cast<std::size_t>(s.batch * s.points * config.side_channels), 0.5f);
  if (config.use_fundamental) {
    PairFrames identity;
    identity.K1 = identity.K2 = identity.T1 = identity.T2 = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    b.frames.assign(static_cast<std::size_t>(s.batch), identity);
  }
  return b;
}

// One untimed run (pipelines, recording, tuning, first touch), then the faster of two timed ones
// of each backend, alternating, so that a load on the machine weighs on both alike.
AutoTimings time_both(ModelBackend& vulkan, ModelBackend& cpu, const ModelConfig& config,
                      const AutoShape& s) {
  const Batch batch = timing_batch(config, s);
  auto once = [&](ModelBackend& b) {
    const auto start = std::chrono::steady_clock::now();
    if (s.training)
      b.train_step(batch, 0, LossConfig{}, AdamConfig{});
    else
      b.forward(batch, false);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  once(vulkan);
  once(cpu);
  AutoTimings t{1e300, 1e300};
  for (int i = 0; i < 2; ++i) {
    t.vulkan_s = std::min(t.vulkan_s, once(vulkan));
    t.cpu_s = std::min(t.cpu_s, once(cpu));
  }
  return t;
}

nlohmann::json read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in.good()) return nullptr;
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g s", s);
  return text;
}

}  // namespace

AutoShape timed_shape(const AutoShape& shape) {
  AutoShape t = shape;
  t.batch = std::clamp<std::int64_t>(shape.batch, 1, kAutoMaxBatch);
  t.points = std::max<std::int64_t>(1, (shape.points + kAutoPointsStep - 1) / kAutoPointsStep) *
             kAutoPointsStep;
  return t;
}

bool vulkan_is_faster(const AutoTimings& t) { return !(t.cpu_s < t.vulkan_s); }

std::string device_choice_cache_path() {
  const std::string tuning = rt::matmul_tuning_cache_path();
  if (tuning.empty()) return "";
  return (std::filesystem::path(tuning).parent_path() / "device_choice.json").string();
}

std::string auto_timing_key(const rt::DeviceInfo& device, const ModelConfig& config,
                            layers::Precision precision, const AutoShape& timed, int cpu_threads) {
  std::ostringstream key;
  key << version_text() << " | " << device.name << " " << device.vendor_id << ":"
      << device.device_id << " " << device.driver_name << " " << device.driver_version << " | "
      << layers::precision_name(precision) << " | C" << config.net_channels << " K"
      << config.clusters << " depth " << config.net_depth << " iter " << config.iter_num
      << " sides " << config.side_channels << (config.use_fundamental ? " F" : " E") << " | B"
      << timed.batch << " N" << timed.points << (timed.training ? " train" : " eval") << " | "
      << cpu_threads << " threads on the " << cpu_network_name(cpu_fallback(precision));
  return key.str();
}

std::optional<AutoTimings> read_auto_timings(const std::string& path, const std::string& key) {
  if (path.empty() || !std::filesystem::exists(path)) return std::nullopt;
  const nlohmann::json j = read_file(path);
  auto distrust = [&](const std::string& why) -> std::optional<AutoTimings> {
    std::fprintf(stderr, "oanet: ignoring the device auto timings in %s: %s; timing again\n",
                 path.c_str(), why.c_str());
    return std::nullopt;
  };
  if (!j.is_object() || j.value("format", "") != kFormat || j.value("version", 0) != kVersion ||
      !j.contains("entries") || !j["entries"].is_object())
    return distrust("not a device choice file of this version");
  if (!j["entries"].contains(key)) return std::nullopt;
  const nlohmann::json& e = j["entries"][key];
  AutoTimings t;
  for (auto [name, value] : {std::pair("vulkan_s", &t.vulkan_s), std::pair("cpu_s", &t.cpu_s)}) {
    if (!e.is_object() || !e.contains(name) || !e[name].is_number())
      return distrust(std::string("its entry has no number '") + name + "'");
    *value = e[name].get<double>();
    if (!std::isfinite(*value) || *value <= 0)
      return distrust(std::string("its '") + name + "' is not a positive time");
  }
  return t;
}

void write_auto_timings(const std::string& path, const std::string& key, const AutoTimings& t) {
  nlohmann::json j = read_file(path);
  if (!j.is_object() || j.value("format", "") != kFormat || j.value("version", 0) != kVersion ||
      !j.contains("entries") || !j["entries"].is_object())
    j = {{"format", kFormat}, {"version", kVersion}, {"entries", nlohmann::json::object()}};
  j["entries"][key] = {{"vulkan_s", t.vulkan_s}, {"cpu_s", t.cpu_s}};
  std::error_code error;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), error);
  OANET_CHECK(!error, "cannot create the folder of ", path, ": ", error.message());
  write_file_atomically(path, j.dump(1) + "\n", Writers::kOneProcess, Owner::kProgram);  // a cache
}

AutoDecision decide_auto_device(const ModelConfig& config, layers::Precision precision,
                                const AutoShape& shape) {
  AutoDecision d;
  const char* chosen = std::getenv("OANET_DEVICE");
  if (chosen && *chosen) return d;  // the user named the device: use it
  const std::vector<rt::DeviceInfo> devices = rt::list_devices();
  const rt::DeviceInfo& best = devices[rt::select_device(devices, "")];
  if (best.type != VK_PHYSICAL_DEVICE_TYPE_CPU && best.type != VK_PHYSICAL_DEVICE_TYPE_OTHER)
    return d;
  const AutoShape timed = timed_shape(shape);
  const std::string path = device_choice_cache_path();
  const std::string key = auto_timing_key(best, config, precision, timed, omp_get_max_threads());
  std::optional<AutoTimings> timings = read_auto_timings(path, key);
  const std::string shape_text = "B " + std::to_string(timed.batch) + ", N " +
                                 std::to_string(timed.points) +
                                 (timed.training ? ", a training step" : ", an eval forward");
  if (!timings) {
    std::fprintf(stderr, "oanet: device auto: timing %s on %s and on the %s (once; cached in %s)\n",
                 shape_text.c_str(), best.name.c_str(),
                 cpu_network_name(cpu_fallback(precision)).c_str(),
                 path.empty() ? "no folder" : path.c_str());
    layers::NetworkOptions options;
    options.precision = precision;
    auto vulkan = std::make_unique<layers::VulkanBackend>(config, options);
    const std::unique_ptr<ModelBackend> cpu = make_cpu_network(config, cpu_fallback(precision));
    const ModelState<float> state = initial_model_state(config, 1);
    vulkan->set_state(state);
    cpu->set_state(state);
    timings = time_both(*vulkan, *cpu, config, timed);
    if (!path.empty()) {
      try {
        write_auto_timings(path, key, *timings);
      } catch (const Error& e) {
        std::fprintf(stderr, "oanet: device auto: the timings are not cached: %s\n", e.what());
      }
    }
    // A training step moved the weights and Adam's state: the command gets a fresh backend.
    if (!timed.training) d.backend = std::move(vulkan);
  }
  d.vulkan = vulkan_is_faster(*timings);
  d.why = "timed at " + shape_text + ": " + seconds(timings->vulkan_s) + " on " + best.name + ", " +
          seconds(timings->cpu_s) + " on the " + cpu_network_name(cpu_fallback(precision));
  if (!d.vulkan) d.backend.reset();
  return d;
}

}  // namespace oanet::backends
