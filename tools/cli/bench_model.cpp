// `oanet bench model --device cpu`: forward and forward+backward time of the model (default
// configuration) at B = 1 and B = 8 with N = 2000, medians of a few repeats after one warm-up,
// with the analytic FLOPs of each pass (host/reference/flop_count.h), the achieved GFLOP/s and
// the peak resident memory of the process.
#include <omp.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "host/reference/flop_count.h"
#include "host/reference/oanet_model.h"
#include "tools/cli/args.h"
#include "tools/cli/bench.h"
#include "tools/cli/bench_model_vulkan.h"

namespace oanet::cli {
namespace {

struct ModelTiming {
  std::int64_t batch = 0, points = 0;
  double forward_s = 0, train_s = 0;     // medians: eval forward; train forward + losses + backward
  double forward_cpu_s = 0, train_cpu_s = 0;  // the same passes' process CPU time (all threads)
  reference::ModelFlops flops;
  double peak_rss_mib = 0;               // of the process so far (getrusage ru_maxrss)
};

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Median {
  double wall_s = 0, cpu_s = 0;
};

// Medians of wall time and of process CPU time: on a loaded machine the CPU time still measures
// the work (for one thread), the wall time does not.
template <class F>
Median median_seconds(int repeats, F&& run) {
  run();  // warm-up: first-touch of every buffer
  std::vector<double> wall, cpu;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = cpu_seconds();
    run();
    cpu.push_back(cpu_seconds() - cpu_start);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

// Parameters U(±1/√fan_in) (PyTorch's default bound for conv weights and biases), BatchNorm
// γ = 1, β = 0 and running statistics (0, 1); correspondences uniform in [−1, 1], half inliers.
ModelState<float> random_state(const ModelTables& tables, std::mt19937& rng) {
  ModelState<float> state;
  state.parameters.resize(tables.parameters.total_size());
  for (const TensorSpec& spec : tables.parameters.specs()) {
    float* p = state.parameters.data() + spec.offset;
    if (spec.role == TensorRole::kBnWeight || spec.role == TensorRole::kBnBias) {
      std::fill(p, p + spec.size, spec.role == TensorRole::kBnWeight ? 1.0f : 0.0f);
      continue;
    }
    const double fan_in = spec.role == TensorRole::kConvWeight
                              ? static_cast<double>(spec.size / spec.shape[0])
                              : static_cast<double>(tables.parameters.at(
                                    spec.name.substr(0, spec.name.size() - 4) + "weight").size /
                                                    spec.size);
    std::uniform_real_distribution<float> u(-1.0f / std::sqrt(fan_in), 1.0f / std::sqrt(fan_in));
    for (std::size_t i = 0; i < spec.size; ++i) p[i] = u(rng);
  }
  state.buffers.resize(tables.buffers.total_size());
  for (const TensorSpec& spec : tables.buffers.specs())
    std::fill(state.buffers.begin() + spec.offset, state.buffers.begin() + spec.offset + spec.size,
              spec.role == TensorRole::kRunningVar ? 1.0f : 0.0f);
  return state;
}

Batch random_batch(std::int64_t b, std::int64_t n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1, 1), label(0, 2e-4f);
  Batch batch;
  batch.batch = b;
  batch.points = n;
  batch.xs.resize(b * n * 4);
  for (float& x : batch.xs) x = u(rng);
  batch.ys.resize(b * n);
  for (float& y : batch.ys) y = label(rng);
  batch.virt.resize(b * kVirtualPoints * 4);
  for (float& v : batch.virt) v = u(rng);
  for (std::int64_t s = 0; s < b; ++s) {
    batch.Rs.insert(batch.Rs.end(), {1, 0, 0, 0, 1, 0, 0, 0, 1});
    batch.ts.insert(batch.ts.end(), {0.6f, 0.0f, 0.8f});
  }
  return batch;
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
}

ModelTiming time_model(const ModelConfig& config, std::int64_t b, std::int64_t n, int repeats) {
  std::mt19937 rng(0);
  reference::OanetModel<float> model(config);
  model.set_state(random_state(model.tables(), rng));
  const auto inputs = reference::ModelInputs<float>::from_batch(random_batch(b, n, rng));
  const LossConfig loss;
  ModelTiming t;
  t.batch = b;
  t.points = n;
  t.flops = reference::count_model_flops(config, b, n);
  const Median forward = median_seconds(repeats, [&] { model.forward(inputs, false); });
  const Median train = median_seconds(repeats, [&] {
    model.forward(inputs, true);
    model.losses(inputs, loss.loss_essential_init_iter, loss);
    model.backward(inputs);
  });
  t.forward_s = forward.wall_s;
  t.forward_cpu_s = forward.cpu_s;
  t.train_s = train.wall_s;
  t.train_cpu_s = train.cpu_s;
  t.peak_rss_mib = peak_rss_mib();
  return t;
}

std::vector<std::int64_t> parse_list(const std::string& text, const std::string& option) {
  std::vector<std::int64_t> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      values.push_back(std::stoll(item));
    } catch (const std::exception&) {
      throw UsageError("oanet bench model: --" + option + " takes comma-separated integers, got '" +
                       text + "'");
    }
    if (values.back() <= 0) throw UsageError("oanet bench model: --" + option + " must be > 0");
  }
  return values;
}

}  // namespace

int run_bench_model(const Args& args) {
  ArgParser parser("bench model",
                   "Forward and forward+backward time of the model on the CPU reference (float), "
                   "with analytic FLOPs, GFLOP/s and peak memory.");
  parser.option("device", "cpu", "cpu | vulkan | all (both, one after the other in one run)")
      .option("batches", "1,8", "batch sizes, comma-separated")
      .option("points", "2000", "correspondences per pair")
      .option("repeats", "3", "timed repeats per pass (median), after one warm-up")
      .option("threads", "0", "OpenMP/Eigen threads (0: all cores)")
      .flag("json", "print the figures as JSON")
      .flag("profile", "Vulkan: GPU time per kernel of one training step (timestamps)");
  if (!parser.parse(args)) return kExitOk;
  const std::string device = parser.get_choice("device", {"cpu", "vulkan", "all"});
  const int repeats = parser.get_int("repeats");
  if (repeats < 1) throw UsageError("oanet bench model: --repeats must be >= 1");
  const int threads = parser.get_int("threads");
  if (threads < 0) throw UsageError("oanet bench model: --threads must be >= 0");
  if (threads > 0) {
    omp_set_num_threads(threads);
    Eigen::setNbThreads(threads);
  }
  const int used_threads = omp_get_max_threads();
  const ModelConfig config;  // the published defaults
  const std::int64_t points = parser.get_int64("points");
  if (points < 1) throw UsageError("oanet bench model: --points must be > 0");

  if (device != "cpu") {
    VulkanModelBenchOptions vulkan{parse_list(parser.get("batches"), "batches"), points, repeats,
                                   parser.get_flag("profile"), parser.get_flag("json")};
    if (device == "vulkan") return run_bench_model_vulkan(vulkan);
    // --device all: the CPU table below, then the Vulkan one, from the same run.
    Args cpu_args = args;
    for (std::size_t i = 0; i + 1 < cpu_args.size(); ++i)
      if (cpu_args[i] == "--device") cpu_args[i + 1] = "cpu";
    for (std::string& a : cpu_args)
      if (a == "--device=all") a = "--device=cpu";
    const int rc = run_bench_model(cpu_args);
    std::printf("\n");
    return rc != kExitOk ? rc : run_bench_model_vulkan(vulkan);
  }

  std::vector<ModelTiming> timings;
  for (std::int64_t b : parse_list(parser.get("batches"), "batches"))
    timings.push_back(time_model(config, b, points, repeats));

  if (parser.get_flag("json")) {
    std::printf("{\"device\": \"cpu\", \"precision\": \"float\", \"net_channels\": %d, "
                "\"clusters\": %d, \"net_depth\": %d, \"iter_num\": %d, \"repeats\": %d, "
                "\"threads\": %d, \"runs\": [",
                config.net_channels, config.clusters, config.net_depth, config.iter_num, repeats,
                used_threads);
    for (std::size_t i = 0; i < timings.size(); ++i) {
      const ModelTiming& t = timings[i];
      const double train_flops = t.flops.forward + t.flops.backward;
      std::printf("%s\n  {\"batch\": %lld, \"points\": %lld, \"forward_s\": %.6f, "
                  "\"forward_cpu_s\": %.6f, \"forward_gflop\": %.4f, \"forward_gflops\": %.3f, "
                  "\"forward_backward_s\": %.6f, \"forward_backward_cpu_s\": %.6f, "
                  "\"forward_backward_gflop\": %.4f, \"forward_backward_gflops\": %.3f, "
                  "\"peak_rss_mib\": %.1f}",
                  i ? "," : "", static_cast<long long>(t.batch), static_cast<long long>(t.points),
                  t.forward_s, t.forward_cpu_s, t.flops.forward * 1e-9,
                  t.flops.forward * 1e-9 / t.forward_s, t.train_s, t.train_cpu_s,
                  train_flops * 1e-9, train_flops * 1e-9 / t.train_s, t.peak_rss_mib);
    }
    std::printf("\n]}\n");
    return kExitOk;
  }
  std::printf("CPU reference (float), default model (C %d, K %d, depth %d, iter_num %d); "
              "%d threads; median of %d after a warm-up\n\n",
              config.net_channels, config.clusters, config.net_depth, config.iter_num,
              used_threads, repeats);
  std::printf("%5s %6s  %-17s %9s %9s %9s %9s  %14s\n", "B", "N", "pass", "wall (s)",
              "CPU (s)", "GFLOP", "GFLOP/s", "peak RSS (MiB)");
  for (const ModelTiming& t : timings) {
    const double train_flops = t.flops.forward + t.flops.backward;
    std::printf("%5lld %6lld  %-17s %9.3f %9.3f %9.2f %9.2f  %14.0f\n",
                static_cast<long long>(t.batch), static_cast<long long>(t.points), "forward (eval)",
                t.forward_s, t.forward_cpu_s, t.flops.forward * 1e-9,
                t.flops.forward * 1e-9 / t.forward_s, t.peak_rss_mib);
    std::printf("%5s %6s  %-17s %9.3f %9.3f %9.2f %9.2f\n", "", "", "forward+backward",
                t.train_s, t.train_cpu_s, train_flops * 1e-9, train_flops * 1e-9 / t.train_s);
  }
  std::printf("\nGFLOP/s: analytic FLOPs (host/reference/flop_count.h) / median wall time; CPU: "
              "median process CPU time of the pass (all threads); peak RSS: of the process up "
              "to that row (getrusage)\n");
  return kExitOk;
}

}  // namespace oanet::cli
