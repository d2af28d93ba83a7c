// `oanet bench <what>`: one benchmark per bench_<what>.cpp, each a subcommand of `oanet bench`
// (cmd_bench.cpp) configured by its options struct, whose initializers are the defaults. Each
// prints medians (and --json) and returns an exit code.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "backends/backend_factory.h"
#include "host/core/config.h"
#include "host/parallel/communicator.h"
#include "layers/precision.h"

namespace CLI {
class App;
}

namespace oanet::cli {

struct BenchMatmulOptions {
  int repeats = 5;
  std::string tiles = "auto";  // wg_x,wg_y,tm,tn,bk, or the device's own configuration
  bool profile = false;        // also GPU timestamps of the dispatch alone
  bool json = false;
};

// `bench matmul`, its options bound to |options| (bench_matmul.cpp).
CLI::App* add_bench_matmul_command(CLI::App& bench, BenchMatmulOptions& options);
int run_bench_matmul(const BenchMatmulOptions& options);

struct BenchModelOptions {
  std::string device = "cpu";  // cpu | vulkan | all
  std::vector<std::int64_t> batches{1, 8};
  // The Vulkan rows' modes; empty: fast, exact, and half where the device supports it.
  std::vector<std::string> precisions;
  // The CPU rows: fast (the fast CPU network) and float (the CPU reference), in this order.
  std::vector<std::string> cpu_precisions{layers::precision_name(layers::CpuPrecision::kFast),
                                          layers::precision_name(layers::CpuPrecision::kFloat)};
  std::int64_t points = 2000;
  int repeats = 3;
  int threads = 0;       // OpenMP, Eigen and OpenBLAS threads (apply_thread_count), 0: all cores
  bool profile = false;  // Vulkan: per-layer and per-kernel GPU timestamps of one training step
  bool json = false;
};

// `bench model`, its options bound to |options| (bench_model.cpp).
CLI::App* add_bench_model_command(CLI::App& bench, BenchModelOptions& options);
int run_bench_model(const BenchModelOptions& options);

struct BenchTrainParallelOptions {
  std::int64_t batch = 8;  // global
  std::int64_t points = 2000;
  int steps = 3;
  backends::DeviceChoice device;
  parallel::RankOptions ranks;
  std::string reduction = "ordered";
  ModelConfig model;  // published defaults
  bool json = false;
};

// `bench train-parallel`, its options bound to |options| (bench_train_parallel.cpp).
CLI::App* add_bench_train_parallel_command(CLI::App& bench, BenchTrainParallelOptions& options);
int run_bench_train_parallel(BenchTrainParallelOptions options);

}  // namespace oanet::cli
