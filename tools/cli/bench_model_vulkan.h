// `oanet bench model --device vulkan|all`: the Vulkan network's side of the model benchmark.
#pragma once
#include "tools/cli/bench.h"

namespace oanet::cli {

// Eval forward and training step (forward + losses + backward + Adam) of the default model on the
// Vulkan device: medians after a warm-up, analytic FLOPs (host/reference/flop_count.h), GFLOP/s
// against the matmul's own rate on the device (a 1×1 conv of 128 → 128 channels over N points),
// device memory held, and with options.profile the GPU time per layer and per kernel. Returns an
// exit code.
int run_bench_model_vulkan(const BenchModelOptions& options);

}  // namespace oanet::cli
