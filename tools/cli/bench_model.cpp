// `oanet bench model`: its options, the --device dispatch, and the CPU side (the Vulkan one is
// bench_model_vulkan.cpp): forward and forward+backward time of the model (default
// configuration) at B = 1 and B = 8 with N = 2000 on the fast CPU network and the CPU reference,
// medians of a few repeats after one warm-up, with the analytic FLOPs of each pass
// (host/reference/flop_count.h), the achieved GFLOP/s, the fast network's speed-up over the
// reference in the same run, and the peak resident memory of the process beside what the
// reference's footprint says a training step needs (host/reference/reference_footprint.h), which
// is checked against the available memory before anything is allocated.
#include <omp.h>
#include <sys/resource.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "backends/backend_factory.h"
#include "backends/bench_inputs.h"
#include "host/core/json_text.h"
#include "host/cpu/blas.h"
#include "host/cpu/fast_network.h"
#include "host/reference/flop_count.h"
#include "host/reference/oanet_model.h"
#include "host/reference/reference_footprint.h"
#include "host/train/parameter_init.h"
#include "layers/precision.h"
#include "tools/cli/args.h"
#include "tools/cli/bench.h"
#include "tools/cli/bench_model_vulkan.h"

namespace oanet::cli {
namespace {

struct ModelTiming {
  std::string precision;  // fast (the fast CPU network) or float (the CPU reference)
  std::int64_t batch = 0, points = 0;
  double forward_s = 0, train_s = 0;  // medians: eval forward; train forward + losses + backward
  double forward_cpu_s = 0, train_cpu_s = 0;  // the same passes' process CPU time (all threads)
  reference::ModelFlops flops;
  double peak_rss_mib = 0;  // of the process so far (getrusage ru_maxrss)
  double need_mib = 0;      // reference_peak_bytes of a training step
};

// The CPU networks' precision names (layers/precision.h): fast, float; double is check-parity's.
std::vector<std::string> cpu_model_precisions() {
  return {layers::precision_name(layers::CpuPrecision::kFast),
          layers::precision_name(layers::CpuPrecision::kFloat)};
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
}

template <class Network>
ModelTiming time_model(const ModelConfig& config, std::int64_t b, std::int64_t n, int repeats) {
  reference::check_reference_fits(config, b, n, true, 0, reference::available_host_memory());
  reference::OanetModel<float, Network> model(config);
  model.set_state(initial_model_state(config, 0));
  const auto inputs = reference::ModelInputs<float>::from_batch(backends::bench_batch(b, n, 1));
  const LossConfig loss;
  ModelTiming t;
  t.precision = layers::precision_name(std::is_same_v<Network, cpu::FastNetwork>
                                           ? layers::CpuPrecision::kFast
                                           : layers::CpuPrecision::kFloat);
  t.batch = b;
  t.points = n;
  t.flops = reference::count_model_flops(config, b, n);
  const backends::Median forward =
      backends::median_seconds(repeats, [&] { model.forward(inputs, false); });
  const backends::Median train = backends::median_seconds(repeats, [&] {
    model.forward(inputs, true);
    model.losses(inputs, loss.loss_essential_init_iter, loss);
    model.backward(inputs);
  });
  t.forward_s = forward.wall_s;
  t.forward_cpu_s = forward.cpu_s;
  t.train_s = train.wall_s;
  t.train_cpu_s = train.cpu_s;
  t.peak_rss_mib = peak_rss_mib();
  t.need_mib = reference::reference_peak_bytes(config, b, n, true) / 1048576.0;
  return t;
}

// The forward and forward+backward speed-up of |fast| over |reference| (same B and N).
void print_speedup(const ModelTiming& fast, const ModelTiming& reference) {
  std::printf("%5lld %6lld  fast network / reference: forward %.2fx, forward+backward %.2fx\n",
              static_cast<long long>(fast.batch), static_cast<long long>(fast.points),
              reference.forward_s / fast.forward_s, reference.train_s / fast.train_s);
}

// The CPU side: the fast network's and the reference's table, or JSON.
int run_bench_model_cpu(const BenchModelOptions& o) {
  const ModelConfig config;  // the published defaults
  const int repeats = o.repeats;
  const int used_threads = omp_get_max_threads();
  std::vector<ModelTiming> timings;  // per batch: the precisions asked for, in their order
  for (std::int64_t b : o.batches)
    for (const std::string& precision : o.cpu_precisions)
      timings.push_back(
          layers::cpu_precision(precision) == layers::CpuPrecision::kFast
              ? time_model<cpu::FastNetwork>(config, b, o.points, repeats)
              : time_model<reference::ReferenceNetwork>(config, b, o.points, repeats));

  if (o.json) {
    std::printf(
        "{\"device\": \"cpu\", \"net_channels\": %d, \"clusters\": %d, "
        "\"net_depth\": %d, \"iter_num\": %d, \"repeats\": %d, \"threads\": %d, "
        "\"gemm_threads\": %d, \"blas\": %s, \"runs\": [",
        config.net_channels, config.clusters, config.net_depth, config.iter_num, repeats,
        used_threads, cpu::gemm_threads(), json_string(cpu::blas_description()).c_str());
    for (std::size_t i = 0; i < timings.size(); ++i) {
      const ModelTiming& t = timings[i];
      const double train_flops = t.flops.forward + t.flops.backward;
      std::printf(
          "%s\n  {\"precision\": \"%s\", \"batch\": %lld, \"points\": %lld, "
          "\"forward_s\": %.6f, \"forward_cpu_s\": %.6f, \"forward_gflop\": %.4f, "
          "\"forward_gflops\": %.3f, \"forward_backward_s\": %.6f, "
          "\"forward_backward_cpu_s\": %.6f, \"forward_backward_gflop\": %.4f, "
          "\"forward_backward_gflops\": %.3f, \"peak_rss_mib\": %.1f, "
          "\"activations_mib\": %.1f}",
          i ? "," : "", t.precision.c_str(), static_cast<long long>(t.batch),
          static_cast<long long>(t.points), t.forward_s, t.forward_cpu_s, t.flops.forward * 1e-9,
          t.flops.forward * 1e-9 / t.forward_s, t.train_s, t.train_cpu_s, train_flops * 1e-9,
          train_flops * 1e-9 / t.train_s, t.peak_rss_mib, t.need_mib);
    }
    std::printf("\n]}\n");
    return kExitOk;
  }
  std::printf(
      "CPU: fast CPU network (float, on %s; products split over %d threads) and CPU "
      "reference (float); "
      "default model (C %d, K %d, depth %d, iter_num %d); %d threads; median of %d after "
      "a warm-up\n\n",
      cpu::blas_description().c_str(), cpu::gemm_threads(), config.net_channels, config.clusters,
      config.net_depth, config.iter_num, used_threads, repeats);
  std::printf("%-9s %5s %6s  %-17s %9s %9s %9s %9s  %14s  %16s\n", "precision", "B", "N", "pass",
              "wall (s)", "CPU (s)", "GFLOP", "GFLOP/s", "peak RSS (MiB)", "activations (MiB)");
  for (const ModelTiming& t : timings) {
    const double train_flops = t.flops.forward + t.flops.backward;
    std::printf("%-9s %5lld %6lld  %-17s %9.3f %9.3f %9.2f %9.2f  %14.0f  %16.0f\n",
                t.precision.c_str(), static_cast<long long>(t.batch),
                static_cast<long long>(t.points), "forward (eval)", t.forward_s, t.forward_cpu_s,
                t.flops.forward * 1e-9, t.flops.forward * 1e-9 / t.forward_s, t.peak_rss_mib,
                t.need_mib);
    std::printf("%-9s %5s %6s  %-17s %9.3f %9.3f %9.2f %9.2f\n", "", "", "", "forward+backward",
                t.train_s, t.train_cpu_s, train_flops * 1e-9, train_flops * 1e-9 / t.train_s);
  }
  const std::size_t per_batch = o.cpu_precisions.size();
  if (per_batch == 2) {
    std::printf("\n");
    for (std::size_t i = 0; i + 1 < timings.size(); i += 2) {
      const bool fast_first =
          layers::cpu_precision(timings[i].precision) == layers::CpuPrecision::kFast;
      print_speedup(fast_first ? timings[i] : timings[i + 1],
                    fast_first ? timings[i + 1] : timings[i]);
    }
  }
  std::printf(
      "\nfast: the fast CPU network (host/cpu); float: the CPU reference "
      "(host/reference). GFLOP/s: analytic FLOPs (host/reference/flop_count.h) / median "
      "wall time; CPU: median process CPU time of the pass (all threads); peak RSS: of the "
      "process up to that row (getrusage); activations: what the reference's training "
      "step keeps (host/reference/reference_footprint.h), a bound for the fast network\n");
  return kExitOk;
}

}  // namespace

CLI::App* add_bench_model_command(CLI::App& bench, BenchModelOptions& o) {
  CLI::App& app = *bench.add_subcommand(
      "model",
      "Forward and forward+backward time of the whole model (published defaults) on the fast "
      "CPU network and the CPU reference and/or the Vulkan network (--device cpu|vulkan|all), "
      "with analytic FLOPs, GFLOP/s, peak memory and, with --profile, the GPU time per layer "
      "and per kernel.");
  configure_command(app);
  add_option(app, "device", o.device, "cpu | vulkan | all (both, one after the other in one run)")
      ->check(CLI::IsMember({"cpu", "vulkan", "all"}));
  add_option(app, "batches", o.batches, "batch sizes, comma-separated")
      ->delimiter(',')
      ->check(at_least(1));
  add_option(app, "precision", o.precisions,
             "Vulkan modes, comma-separated: fast, exact, half (default: fast, exact, and half "
             "where the device supports it); the CPU reference runs in float")
      ->delimiter(',')
      ->check(CLI::IsMember(layers::precision_choices(layers::PrecisionsOf::kVulkan)));
  add_option(app, "points", o.points, "correspondences per pair")->check(at_least(1));
  add_option(app, "repeats", o.repeats, "timed repeats per pass (median), after one warm-up")
      ->check(at_least(1));
  add_option(app, "cpu-precision", o.cpu_precisions,
             "CPU rows, comma-separated: fast (the fast CPU network), float (the CPU reference)")
      ->delimiter(',')
      ->check(CLI::IsMember(cpu_model_precisions()));
  add_option(app, "threads", o.threads, "OpenMP, Eigen and OpenBLAS threads (0: all cores)")
      ->check(at_least(0));
  add_flag(app, "json", o.json, "print the figures as JSON");
  add_flag(app, "profile", o.profile,
           "Vulkan: GPU time per layer and per kernel of a training step, and per kernel of an "
           "eval forward (timestamps; each node's median over the repeats)");
  return &app;
}

int run_bench_model(const BenchModelOptions& o) {
  backends::apply_thread_count(o.threads);
  if (o.device == "vulkan") return run_bench_model_vulkan(o);
  const int rc = run_bench_model_cpu(o);
  if (o.device == "cpu" || rc != kExitOk) return rc;
  std::printf("\n");  // --device all: the Vulkan table after the CPU one, from the same run
  return run_bench_model_vulkan(o);
}

}  // namespace oanet::cli
