// `oanet bench model --device cpu`: forward and forward+backward time of the model (default
// configuration) at B = 1 and B = 8 with N = 2000, medians of a few repeats after one warm-up,
// with the analytic FLOPs of each pass (host/reference/flop_count.h), the achieved GFLOP/s and
// the peak resident memory of the process.
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "host/reference/flop_count.h"
#include "host/train/parameter_init.h"
#include "host/reference/oanet_model.h"
#include "tools/cli/args.h"
#include "tools/cli/bench.h"
#include "tools/cli/bench_inputs.h"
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

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
}

ModelTiming time_model(const ModelConfig& config, std::int64_t b, std::int64_t n, int repeats) {
  reference::OanetModel<float> model(config);
  model.set_state(initial_model_state(config, 0));
  const auto inputs = reference::ModelInputs<float>::from_batch(bench_batch(b, n, 1));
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
