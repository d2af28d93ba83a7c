// `oanet bench model --device vulkan|all`: the Vulkan network's side of the model benchmark.
#pragma once
#include <cstdint>
#include <vector>

namespace oanet::cli {

struct VulkanModelBenchOptions {
  std::vector<std::int64_t> batches{1, 8};
  std::int64_t points = 2000;
  int repeats = 3;
  bool profile = false;  // per-layer and per-kernel GPU timestamps of one training step
  bool json = false;
};

// Eval forward and training step (forward + losses + backward + Adam) of the default model on the
// Vulkan device: medians after a warm-up, analytic FLOPs (host/reference/flop_count.h), GFLOP/s
// against the matmul's own rate on the device (a 1×1 conv of 128 → 128 channels over N points),
// device memory held, and with |profile| the GPU time per layer and per kernel. Returns an exit
// code.
int run_bench_model_vulkan(const VulkanModelBenchOptions& options);

}  // namespace oanet::cli
