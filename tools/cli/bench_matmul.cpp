// `oanet bench matmul`: median GFLOP/s of the Vulkan matmul (the device's selected tile
// configuration and the other variant) and of Eigen on the CPU, in the same run, for the 1×1
// convolution shapes W (M×K) · X (K×N): 128×128×2000 and 500×500×128; plus the device's FMA
// ceiling (shaders/runtime/peak_fma.comp) and the fraction of it the matmul reaches.
// Times are wall clock around Graph::run (submit + wait, ~50 µs, included), after one warm-up.
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "host/core/json_text.h"
#include "runtime/context.h"
#include "runtime/graph.h"
#include "runtime/matmul.h"
#include "tools/cli/args.h"
#include "tools/cli/bench.h"
#include "tools/cli/device_ceiling.h"

namespace oanet::cli {
namespace {

using Clock = std::chrono::steady_clock;
using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <class F>
double median_seconds(int repeats, F&& run) {
  run();  // warm-up: first-touch page faults, pipeline compilation
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const auto start = Clock::now();
    run();
    times.push_back(std::chrono::duration<double>(Clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

struct ShapeResult {
  std::uint32_t m, k, n;
  double vulkan_gflops, other_variant_gflops, eigen_gflops;
  double gpu_gflops = 0.0;  // from GPU timestamps of the dispatch alone (--profile), 0 if off
};

struct VulkanTiming {
  double gflops = 0.0;      // wall clock around Graph::run
  double gpu_gflops = 0.0;  // GPU timestamps of the dispatch (profile only)
};

VulkanTiming vulkan_timing(rt::Context& ctx, const rt::MatmulOp& op, const rt::MatmulConfig& config,
                           int repeats, bool profile) {
  rt::Buffer a = ctx.allocate_array<float>(std::uint64_t{op.m} * op.k);  // M×K
  rt::Buffer b = ctx.allocate_array<float>(std::uint64_t{op.k} * op.n);  // K×N
  rt::Buffer c = ctx.allocate_array<float>(std::uint64_t{op.m} * op.n);  // M×N
  ctx.upload(a, std::vector<float>(std::uint64_t{op.m} * op.k, 0.5f));
  ctx.upload(b, std::vector<float>(std::uint64_t{op.k} * op.n, 0.25f));
  rt::GraphOptions options;
  options.profile = profile;
  rt::Graph g(ctx, options);
  rt::record_matmul(g, op, rt::whole(a), rt::whole(b), rt::whole(c), nullptr, &config);
  std::vector<double> gpu_seconds;
  VulkanTiming timing;
  timing.gflops = rt::matmul_flops(op) * 1e-9 / median_seconds(repeats, [&] {
    g.run();
    if (g.profiling()) gpu_seconds.push_back(g.timings().at(0).milliseconds * 1e-3);
  });
  if (!gpu_seconds.empty()) {
    std::sort(gpu_seconds.begin(), gpu_seconds.end());
    timing.gpu_gflops = rt::matmul_flops(op) * 1e-9 / gpu_seconds[gpu_seconds.size() / 2];
  }
  return timing;
}

double eigen_gflops(const rt::MatmulOp& op, int repeats) {
  const RowMatrix a = RowMatrix::Constant(op.m, op.k, 0.5f);
  const RowMatrix b = RowMatrix::Constant(op.k, op.n, 0.25f);
  RowMatrix c(op.m, op.n);
  return rt::matmul_flops(op) / median_seconds(repeats, [&] { c.noalias() = a * b; }) * 1e-9;
}

// The other family than |chosen|, as this device would get it.
rt::MatmulConfig other_variant(const rt::MatmulConfig& chosen, const rt::DeviceInfo& device) {
  return chosen.bk == 0 ? rt::shared_tiled_config(device) : rt::register_blocked_config(device);
}

void print_json(const rt::Context& ctx, const rt::MatmulConfig& config, const rt::MatmulConfig& other,
                double ceiling, const std::vector<ShapeResult>& results, int repeats) {
  std::printf("{\"device\": %s, \"config\": %s, \"other_config\": %s, "
              "\"repeats\": %d, \"eigen_threads\": %d, \"device_ceiling_gflops\": %.3f, \"shapes\": [",
              json_string(ctx.device().name).c_str(), json_string(config.describe()).c_str(),
              json_string(other.describe()).c_str(), repeats, Eigen::nbThreads(), ceiling);
  for (std::size_t i = 0; i < results.size(); ++i) {
    const ShapeResult& r = results[i];
    std::printf("%s\n  {\"m\": %u, \"k\": %u, \"n\": %u, \"vulkan_gflops\": %.3f, "
                "\"other_variant_gflops\": %.3f, \"eigen_gflops\": %.3f, "
                "\"fraction_of_ceiling\": %.4f, \"vulkan_over_eigen\": %.4f, "
                "\"gpu_timestamp_gflops\": %.3f}",
                i ? "," : "", r.m, r.k, r.n, r.vulkan_gflops, r.other_variant_gflops,
                r.eigen_gflops, r.vulkan_gflops / ceiling, r.vulkan_gflops / r.eigen_gflops,
                r.gpu_gflops);
  }
  std::printf("\n]}\n");
}

void print_text(const rt::Context& ctx, const rt::MatmulConfig& config, const rt::MatmulConfig& other,
                double ceiling, const std::vector<ShapeResult>& results, int repeats) {
  std::printf("device        %s (%s)\n", ctx.device().name.c_str(),
              rt::device_type_name(ctx.device().type));
  std::printf("matmul config %s\nother variant %s\n", config.describe().c_str(),
              other.describe().c_str());
  std::printf("medians of %d runs; Eigen on %d CPU thread(s)\n", repeats, Eigen::nbThreads());
  std::printf("device FMA ceiling (peak_fma): %.2f GFLOP/s\n\n", ceiling);
  std::printf("%-18s %12s %10s %14s %12s %12s\n", "M x K x N", "vulkan", "of peak", "other variant",
              "eigen (CPU)", "vulkan/eigen");
  for (const ShapeResult& r : results) {
    const std::string shape = std::to_string(r.m) + "x" + std::to_string(r.k) + "x" + std::to_string(r.n);
    std::printf("%-18s %7.2f GF/s %9.1f%% %9.2f GF/s %7.2f GF/s %12.3f\n", shape.c_str(),
                r.vulkan_gflops, 100.0 * r.vulkan_gflops / ceiling, r.other_variant_gflops,
                r.eigen_gflops, r.vulkan_gflops / r.eigen_gflops);
    if (r.gpu_gflops > 0)
      std::printf("%-18s %7.2f GF/s from GPU timestamps of the dispatch alone\n", "", r.gpu_gflops);
  }
}

rt::MatmulConfig parse_tiles(const std::string& text) {
  rt::MatmulConfig c;
  if (std::sscanf(text.c_str(), "%u,%u,%u,%u,%u", &c.wg_x, &c.wg_y, &c.tm, &c.tn, &c.bk) != 5)
    throw UsageError("oanet bench matmul: --tiles wants wg_x,wg_y,tm,tn,bk (e.g. 16,8,4,4,0), got '" +
                     text + "'");
  return c;
}

}  // namespace

CLI::App* add_bench_matmul_command(CLI::App& bench, BenchMatmulOptions& o) {
  CLI::App& app = *bench.add_subcommand(
      "matmul",
      "Median GFLOP/s of the Vulkan matmul and of Eigen (CPU) for 128x128x2000 and 500x500x128 "
      "(M x K x N), and the device's FMA ceiling.");
  configure_command(app);
  add_option(app, "repeats", o.repeats, "timed runs per measurement (after one warm-up)")
      ->check(at_least(1));
  add_option(app, "tiles", o.tiles,
             "matmul tile configuration wg_x,wg_y,tm,tn,bk (bk 0 = register-blocked), or auto");
  add_flag(app, "profile", o.profile, "also time the matmul dispatch alone with GPU timestamps");
  add_flag(app, "json", o.json, "print JSON instead of text");
  return &app;
}

int run_bench_matmul(const BenchMatmulOptions& o) {
  // Read before any Vulkan work: a bad --tiles is a usage error with or without a device.
  const std::optional<rt::MatmulConfig> tiles =
      o.tiles == "auto" ? std::nullopt : std::optional(parse_tiles(o.tiles));
  rt::Context ctx;
  const rt::MatmulConfig config = tiles ? *tiles : rt::matmul_config_for(ctx.device());
  rt::check_matmul_config(config, ctx.device());
  const rt::MatmulConfig other = other_variant(config, ctx.device());
  const double ceiling = device_ceiling_gflops(ctx, o.repeats);
  std::vector<ShapeResult> results;
  for (const auto& [m, k, n] : {std::array<std::uint32_t, 3>{128, 128, 2000}, {500, 500, 128}}) {
    rt::MatmulOp op;
    op.m = m;
    op.k = k;
    op.n = n;
    const VulkanTiming chosen = vulkan_timing(ctx, op, config, o.repeats, o.profile);
    const VulkanTiming alternative = vulkan_timing(ctx, op, other, o.repeats, false);
    results.push_back({m, k, n, chosen.gflops, alternative.gflops, eigen_gflops(op, o.repeats),
                       chosen.gpu_gflops});
  }
  if (o.json) {
    print_json(ctx, config, other, ceiling, results, o.repeats);
  } else {
    print_text(ctx, config, other, ceiling, results, o.repeats);
  }
  return kExitOk;
}

}  // namespace oanet::cli
