#include "tools/cli/bench_model_vulkan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "backends/bench_inputs.h"
#include "host/core/json_text.h"
#include "host/reference/flop_count.h"
#include "host/train/parameter_init.h"
#include "layers/precision.h"
#include "layers/vulkan_backend.h"
#include "runtime/context.h"
#include "runtime/device_info.h"
#include "runtime/matmul.h"
#include "runtime/matmul_tuning.h"
#include "tools/cli/device_ceiling.h"
#include "tools/cli/exit_codes.h"

namespace oanet::cli {
namespace {

// GFLOP/s of the runtime's matmul on the model's dominant shape: a 128 → 128 1×1 conv over N
// points of B samples (the ceiling the network's convolutions can reach on this device).
double matmul_rate(rt::Context& ctx, std::uint32_t batch, std::uint32_t points, int repeats) {
  rt::MatmulOp op;
  op.m = 128;
  op.k = 128;
  op.n = points;
  op.batch = batch;
  op.batch_stride_b = 128 * points;
  rt::Buffer a = ctx.allocate_array<float>(128 * 128);
  rt::Buffer b = ctx.allocate_array<float>(std::uint64_t(batch) * 128 * points);
  rt::Buffer c = ctx.allocate_array<float>(std::uint64_t(batch) * 128 * points);
  ctx.upload(a, std::vector<float>(128 * 128, 0.01f));
  ctx.upload(b, std::vector<float>(std::size_t(batch) * 128 * points, 0.5f));
  rt::Graph g(ctx);
  rt::record_matmul(g, op, rt::whole(a), rt::whole(b), rt::whole(c));
  const double s = backends::median_seconds(repeats, [&] { g.run(); }).wall_s;
  return rt::matmul_flops(op) * 1e-9 / s;
}

struct Row {
  std::string precision;
  std::int64_t batch = 0, points = 0;
  double forward_s = 0, train_s = 0;
  reference::ModelFlops flops;
  double matmul_gflops = 0;
  double device_mib = 0;
  // --profile, from each node's median over the timed repeats: GPU time per kernel label and per
  // layer of a step, and per kernel label of an eval forward, with their totals.
  std::map<std::string, double> kernel_ms;
  std::vector<std::pair<std::string, double>> layer_ms;
  double profiled_ms = 0;
  std::map<std::string, double> forward_kernel_ms;
  double forward_profiled_ms = 0;
};

// GPU time per kernel label of |timings|, and their total.
double sum_kernel_times(const std::vector<rt::NodeTiming>& timings,
                        std::map<std::string, double>& ms) {
  double total = 0;
  for (const rt::NodeTiming& t : timings) {
    ms[t.label] += t.milliseconds;
    total += t.milliseconds;
  }
  return total;
}

// |kernel_ms| as a table, the largest first.
void print_kernel_times(const std::map<std::string, double>& kernel_ms, double total_ms) {
  std::vector<std::pair<double, std::string>> sorted;
  for (const auto& [label, ms] : kernel_ms) sorted.push_back({ms, label});
  std::sort(sorted.rbegin(), sorted.rend());
  for (const auto& [ms, label] : sorted)
    std::printf("  %-32s %10.2f ms %6.1f%%\n", label.c_str(), ms, 100.0 * ms / total_ms);
}

}  // namespace

namespace {

// What every row ran on: the device, its FMA ceiling (measured once) and the tuned matmul
// configuration (whether half mode's forward products took cooperative-matrix fragments, too).
struct RunDevice {
  std::string name, matmul;
  double ceiling = 0;
};

// One row: |b| samples of options.points in mode |precision|, on a backend of its own (a backend's
// buffers are sized for the largest shape it has seen, so its device bytes are this row's only
// when nothing larger ran before).
Row time_row(const BenchModelOptions& options, layers::Precision precision, std::int64_t b,
             RunDevice& run) {
  const ModelConfig config;  // the published defaults
  layers::NetworkOptions net_options;
  net_options.profile = options.profile;
  net_options.precision = precision;
  const ModelState<float> state = initial_model_state(config, 0);
  const LossConfig loss;
  const AdamConfig adam;
  layers::VulkanBackend backend(config, net_options);
  run.name = backend.name();
  run.matmul = backend.tuning().matmul
                   ? backend.tuning().matmul->overall.describe()
                   : rt::matmul_config_for(backend.context().device()).describe();
  if (run.ceiling == 0) run.ceiling = device_ceiling_gflops(backend.context(), options.repeats);
  Row r;
  r.precision = layers::precision_name(precision);
  r.batch = b;
  r.points = options.points;
  const Batch batch = backends::bench_batch(b, options.points, 1);
  backend.set_state(state);
  // --profile: every run's node timings (the warm-up's too, dropped below).
  std::vector<std::vector<rt::NodeTiming>> forward_runs, step_runs;
  const auto profiled = [&](std::vector<std::vector<rt::NodeTiming>>& runs) {
    if (options.profile)
      runs.push_back(
          backend.network(std::uint32_t(b), std::uint32_t(options.points)).last_timings());
  };
  r.forward_s = backends::median_seconds(options.repeats, [&] {
                  backend.forward(batch, false);
                  profiled(forward_runs);
                }).wall_s;
  r.train_s = backends::median_seconds(options.repeats, [&] {
                backend.train_step(batch, loss.loss_essential_init_iter, loss, adam);
                profiled(step_runs);
              }).wall_s;
  r.flops = reference::count_model_flops(config, b, options.points);
  r.device_mib = double(backend.device_bytes()) / (1 << 20);
  if (options.profile) {
    const auto timed = [](std::vector<std::vector<rt::NodeTiming>> runs) {
      runs.erase(runs.begin());  // the warm-up
      return rt::median_timings(runs);
    };
    const std::vector<rt::NodeTiming> step = timed(step_runs);
    r.layer_ms = backend.network(std::uint32_t(b), std::uint32_t(options.points))
                     .train_step_layer_times(step);
    r.profiled_ms = sum_kernel_times(step, r.kernel_ms);
    r.forward_profiled_ms = sum_kernel_times(timed(forward_runs), r.forward_kernel_ms);
  }
  r.matmul_gflops = matmul_rate(backend.context(), std::uint32_t(b), std::uint32_t(options.points),
                                options.repeats);
  return r;
}

// --precision as given, or its default: fast, exact, and half where the device the backend's
// context will open (OANET_DEVICE, else the type preference) supports it.
std::vector<layers::Precision> precisions_to_time(const BenchModelOptions& options) {
  std::vector<layers::Precision> modes;
  for (const std::string& name : options.precisions)
    modes.push_back(layers::vulkan_precision(name));
  if (!modes.empty()) return modes;
  const std::vector<rt::DeviceInfo> devices = rt::list_devices();
  const rt::DeviceInfo& d =
      devices[rt::select_device(devices, rt::ContextOptions::from_environment().device)];
  modes = {layers::Precision::kFast, layers::Precision::kExact};
  if (d.supports_float16()) modes.push_back(layers::Precision::kHalf);
  return modes;
}

}  // namespace

int run_bench_model_vulkan(const BenchModelOptions& options) {
  const ModelConfig config;  // the published defaults
  std::vector<Row> rows;
  RunDevice run;
  for (const layers::Precision precision : precisions_to_time(options)) {
    for (std::int64_t b : options.batches) rows.push_back(time_row(options, precision, b, run));
  }
  const double ceiling = run.ceiling;
  if (options.json) {
    std::printf(
        "{\"device\": %s, \"device_ceiling_gflops\": %.3f, \"matmul_config\": %s, "
        "\"repeats\": %d, \"runs\": [",
        json_string(run.name).c_str(), ceiling, json_string(run.matmul).c_str(), options.repeats);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      const double train = r.flops.forward + r.flops.backward;
      std::printf(
          "%s\n  {\"precision\": %s, \"batch\": %lld, \"points\": %lld, "
          "\"forward_s\": %.6f, \"forward_gflops\": %.3f, \"train_step_s\": %.6f, "
          "\"train_step_gflops\": %.3f, \"matmul_gflops\": %.3f, \"device_mib\": %.1f}",
          i ? "," : "", json_string(r.precision).c_str(), static_cast<long long>(r.batch),
          static_cast<long long>(r.points), r.forward_s, r.flops.forward * 1e-9 / r.forward_s,
          r.train_s, train * 1e-9 / r.train_s, r.matmul_gflops, r.device_mib);
    }
    std::printf("\n]}\n");
    return kExitOk;
  }
  std::printf(
      "Vulkan network on %s, default model (C %d, K %d, depth %d, iter_num %d); "
      "median of %d after a warm-up; device FMA ceiling %.2f GFLOP/s\nmatmul (tuned): %s\n\n",
      run.name.c_str(), config.net_channels, config.clusters, config.net_depth, config.iter_num,
      options.repeats, ceiling, run.matmul.c_str());
  std::printf("%-9s %5s %6s  %-17s %10s %10s %9s %10s %11s %12s\n", "precision", "B", "N", "pass",
              "time (s)", "GFLOP", "GFLOP/s", "of matmul", "of ceiling", "device MiB");
  for (const Row& r : rows) {
    const double train = r.flops.forward + r.flops.backward;
    const double fwd_rate = r.flops.forward * 1e-9 / r.forward_s;
    const double train_rate = train * 1e-9 / r.train_s;
    std::printf("%-9s %5lld %6lld  %-17s %10.3f %10.2f %9.2f %9.0f%% %10.1f%% %12.1f\n",
                r.precision.c_str(), static_cast<long long>(r.batch),
                static_cast<long long>(r.points), "forward (eval)", r.forward_s,
                r.flops.forward * 1e-9, fwd_rate, 100.0 * fwd_rate / r.matmul_gflops,
                100.0 * fwd_rate / ceiling, r.device_mib);
    std::printf("%-9s %5s %6s  %-17s %10.3f %10.2f %9.2f %9.0f%% %10.1f%%\n", "", "", "",
                "train step", r.train_s, train * 1e-9, train_rate,
                100.0 * train_rate / r.matmul_gflops, 100.0 * train_rate / ceiling);
  }
  std::printf(
      "\nmatmul: the runtime's kernel on a 128→128 conv over N points, measured in this run "
      "(%s); ceiling: peak_fma, measured in this run; train step = forward + losses + "
      "backward + Adam, stages + 1 submits; device MiB: every buffer the backend holds "
      "(model arenas, stored maps, workspace)\n",
      rows.empty() ? "" : (std::to_string(rows.back().matmul_gflops) + " GFLOP/s").c_str());
  if (options.profile) {
    for (const Row& r : rows) {
      std::printf(
          "\nGPU time per layer, one train step (each node's median over the %d repeats), %s, B "
          "%lld N %lld (%.1f ms on the GPU):\n",
          options.repeats, r.precision.c_str(), static_cast<long long>(r.batch),
          static_cast<long long>(r.points), r.profiled_ms);
      for (const auto& [label, ms] : r.layer_ms)
        std::printf("  %-44s %10.2f ms %6.1f%%\n", label.c_str(), ms, 100.0 * ms / r.profiled_ms);
      std::printf(
          "\nGPU time per kernel, one train step, %s, B %lld N %lld (%.1f ms on the GPU):\n",
          r.precision.c_str(), static_cast<long long>(r.batch), static_cast<long long>(r.points),
          r.profiled_ms);
      print_kernel_times(r.kernel_ms, r.profiled_ms);
      std::printf(
          "\nGPU time per kernel, one eval forward, %s, B %lld N %lld (%.1f ms on the GPU):\n",
          r.precision.c_str(), static_cast<long long>(r.batch), static_cast<long long>(r.points),
          r.forward_profiled_ms);
      print_kernel_times(r.forward_kernel_ms, r.forward_profiled_ms);
    }
  }
  return kExitOk;
}

}  // namespace oanet::cli
