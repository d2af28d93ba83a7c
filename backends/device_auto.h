// Device auto (DeviceChoice::name "auto": `--device auto`, MatcherOptions::device) where the answer
// is in doubt: the Vulkan device OANET_DEVICE would select runs on the CPU (lavapipe, SwiftShader),
// on the same cores as the CPU network the precision falls back to (cpu_fallback: the fast CPU
// network, or the CPU reference for exact). Both run the command's work once, timed (an eval
// forward, or a training step for `oanet train`, at the command's shape class), and the faster one
// is used. The figures are cached in device_choice.json, next to the matmul tuning cache
// (runtime/matmul_tuning_cache.h), one entry per oanet version, device and driver, precision, model
// size, shape class, mode and CPU thread count, written atomically; an entry that cannot be trusted
// is ignored with one line on stderr and measured again. A GPU (discrete, integrated or virtual) is
// Vulkan without timing: it runs the network an order of magnitude faster than the CPU reference
// (docs/PERFORMANCE.md), and so does a device the user named with OANET_DEVICE.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "host/core/config.h"
#include "host/core/model_api.h"
#include "layers/precision.h"
#include "runtime/device_info.h"

namespace oanet::backends {

// The work a command runs, which auto times.
struct AutoShape {
  std::int64_t batch = 1;
  std::int64_t points = 2000;  // the published dumps' N
  bool training = false;       // a training step instead of an eval forward
};

inline constexpr std::int64_t kAutoMaxBatch = 8;      // larger batches are timed at 8
inline constexpr std::int64_t kAutoPointsStep = 500;  // N is timed rounded up to a multiple

// The shape timed for |shape|: B at most kAutoMaxBatch, N rounded up to kAutoPointsStep.
AutoShape timed_shape(const AutoShape& shape);

struct AutoTimings {
  double vulkan_s = 0, cpu_s = 0;  // seconds per run of the timed shape
};

// Vulkan unless the CPU network is strictly faster.
bool vulkan_is_faster(const AutoTimings& timings);

// device_choice.json in the matmul tuning cache's folder; empty where there is none.
std::string device_choice_cache_path();

// The cache key of timing |timed| with |config| on |device| in |precision| with |cpu_threads|
// (and so against the CPU network |precision| falls back to).
std::string auto_timing_key(const rt::DeviceInfo& device, const ModelConfig& config,
                            layers::Precision precision, const AutoShape& timed, int cpu_threads);

// The timings stored under |key| in the file at |path|; none when the file or the entry is
// missing (silently) or cannot be trusted (one line on stderr naming the file and why).
std::optional<AutoTimings> read_auto_timings(const std::string& path, const std::string& key);

// Stores |timings| under |key|, keeping the file's other entries; atomically (temporary file,
// fsync, rename). Throws oanet::Error naming the file.
void write_auto_timings(const std::string& path, const std::string& key,
                        const AutoTimings& timings);

struct AutoDecision {
  bool vulkan = true;
  std::string why;                        // the figures or the rule; empty for a GPU
  std::unique_ptr<ModelBackend> backend;  // the Vulkan backend that was timed, where reusable
};

// Throws rt::DeviceUnavailable when there is no Vulkan device.
AutoDecision decide_auto_device(const ModelConfig& config, layers::Precision precision,
                                const AutoShape& shape);

}  // namespace oanet::backends
