// `oanet bench matmul`: median GFLOP/s of the Vulkan matmul (the device's selected tile
// configuration and the other variant) and of Eigen on the CPU, in the same run, for the 1×1
// convolution shapes W (M×K) · X (K×N): 128×128×2000 and 500×500×128; plus the device's FMA
// ceiling (shaders/runtime/peak_fma.comp) and the fraction of it the matmul reaches.
// Times are wall clock around Graph::run (submit + wait, ~50 µs, included), after one warm-up.
// Then one row per kernel variant (plain, bias, affine-ReLU operand, the compensated ones, and the
// backward products Aᵀ·B and A·Bᵀ, and the *_half rows of --precision half's float16 maps where
// the device supports them, and their *_half_cooperative twins where it has
// VK_NV_cooperative_matrix) on 128×128×2000, with the default configuration and with the tuned one
// (runtime/matmul_tuner.h: read from the cache, or measured now and cached).
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "base/error.h"
#include "host/core/float16.h"
#include "host/core/json_text.h"
#include "runtime/context.h"
#include "runtime/graph.h"
#include "runtime/matmul.h"
#include "runtime/matmul_tuner.h"
#include "tools/cli/args.h"
#include "tools/cli/bench.h"
#include "tools/cli/device_ceiling.h"
#include "tools/cli/exit_codes.h"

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
  rt::record_matmul(g, op, rt::whole(a), rt::whole(b), rt::whole(c), &config);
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

// One row per kernel variant: the conv shape W (128×128) · X (128×2000) and its backward products.
struct VariantRow {
  const char* name;
  rt::MatmulOp op;
  bool bias = false, affine = false, divided = false, residual = false;
  // --precision half's maps: the map operand (B, or A of the divided product), the addend and C
  // stored as float16 (rows shown only where the device supports it).
  bool half = false;
  bool cooperative = false;  // on the VK_NV cooperative-matrix kernel (half rows only)
  bool float_b = false;      // the divided product of a float B (no low half: matmul_divisor)
  double default_gflops = 0.0, tuned_gflops = 0.0;
};

// The rows |device| runs (the *_half ones only where it supports float16 maps).
std::vector<VariantRow> variant_rows(const rt::DeviceInfo& device) {
  rt::MatmulOp compensated = rt::matmul_op(128, 128, 2000);
  compensated.compensated = true;
  std::vector<VariantRow> rows = {
      {"matmul (A*B)", rt::matmul_op(128, 128, 2000)},
      {"matmul_bias", rt::matmul_op(128, 128, 2000), true},
      {"matmul_bias_affine_relu", rt::matmul_op(128, 128, 2000), true, true},
      {"matmul_bias_affine_relu_residual", rt::matmul_op(128, 128, 2000), true, true, false, true},
      {"matmul_compensated", compensated},
      {"matmul_compensated_bias", compensated, true},
      {"matmul_divided", rt::matmul_op(128, 128, 2000), false, false, true},
      {"matmul_compensated_divided", compensated, false, false, true},
      {"matmul_divisor (float B)", rt::matmul_op(128, 128, 2000), false, false, true, false, false,
       false, true},
      {"matmul At*B (dX = Wt*dY)", rt::matmul_op(128, 128, 2000, true, false)},
      {"matmul A*Bt (dW = dY*Xt)", rt::matmul_op(128, 2000, 128, false, true)},
      {"matmul_affine_relu A*Bt (dW)", rt::matmul_op(128, 2000, 128, false, true), false, true},
      {"matmul_bias_affine_relu_half", rt::matmul_op(128, 128, 2000), true, true, false, false,
       true},
      {"matmul_bias_affine_relu_residual_half", rt::matmul_op(128, 128, 2000), true, true, false,
       true, true},
      {"matmul_divided_half", rt::matmul_op(128, 128, 2000), false, false, true, false, true},
      {"matmul_bias_affine_relu_half_cooperative", rt::matmul_op(128, 128, 2000), true, true, false,
       false, true, true},
      {"matmul_bias_affine_relu_residual_half_cooperative", rt::matmul_op(128, 128, 2000), true,
       true, false, true, true, true}};
  std::erase_if(rows, [&](const VariantRow& r) {
    return (r.half && !device.supports_float16()) ||
           (r.cooperative && !device.supports_cooperative_matrix());
  });
  return rows;
}

// |count| elements of |element|, each |value|.
rt::Buffer constant_array(rt::Context& ctx, std::uint64_t count, float value,
                          rt::Element element = rt::Element::kFloat32) {
  rt::Buffer buffer = ctx.allocate((count * rt::element_bytes(element) + 15) / 16 * 16);
  if (element == rt::Element::kFloat32) {
    ctx.upload(buffer, std::vector<float>(count, value));
  } else {
    const std::vector<std::uint16_t> bits(count, float_to_float16(value));
    ctx.upload(buffer, bits.data(), count * 2);
  }
  return buffer;
}

// The products the tuner measures: both benchmark shapes and the backward products.
std::vector<rt::MatmulOp> tuning_shapes() {
  return {rt::matmul_op(128, 128, 2000), rt::matmul_op(500, 500, 128), rt::matmul_op(128, 128, 2000, true, false),
          rt::matmul_op(128, 2000, 128, false, true)};
}

// Median GFLOP/s (wall clock) of |row|'s variant with |config|.
double variant_gflops(rt::Context& ctx, const VariantRow& row, const rt::MatmulConfig& config,
                      int repeats) {
  const rt::MatmulOp& shape = row.op;
  const std::uint64_t ab = std::uint64_t{shape.m} * shape.k, bn = std::uint64_t{shape.k} * shape.n;
  const std::uint64_t mn = std::uint64_t{shape.m} * shape.n;
  const std::uint64_t affine_rows = shape.transpose_b ? shape.n : shape.k;
  const rt::Element map = row.half ? rt::Element::kFloat16 : rt::Element::kFloat32;
  const rt::Element a_element = row.divided ? map : rt::Element::kFloat32;
  const rt::Element b_element = row.divided ? rt::Element::kFloat32 : map;
  const rt::Buffer a = constant_array(ctx, ab, 0.5f, a_element);
  const rt::Buffer b = constant_array(ctx, bn, 0.25f, b_element);
  const rt::Buffer b_lo = constant_array(ctx, bn, 0.0f);
  const rt::Buffer c = constant_array(ctx, mn, 0.0f, map),
                   addend = constant_array(ctx, mn, 1.0f, map);
  const rt::Buffer bias = constant_array(ctx, shape.m, 0.125f);
  const rt::Buffer affine = constant_array(ctx, 2 * affine_rows, 0.5f);
  const rt::Buffer divisor = constant_array(ctx, 2ull * shape.n, 1.0f);
  const rt::BufferRange bias_range = rt::whole(bias), affine_range = rt::whole(affine);
  const rt::BufferRange b_lo_range = rt::whole(b_lo), divisor_range = rt::whole(divisor);
  const rt::BufferRange addend_range = rt::element_range(addend, map, 0, mn);
  rt::MatmulOp op = shape;
  if (row.affine) op.prologue.affine_relu = &affine_range;
  if (row.residual) op.epilogue.addend = &addend_range;
  if (row.bias) op.epilogue.bias = &bias_range;
  if (row.divided) op.pair = {row.float_b ? nullptr : &b_lo_range, &divisor_range};
  rt::MatmulConfig used = config;
  if (row.cooperative) used.cooperative = rt::Cooperative::kNvidia;
  rt::Graph g(ctx);
  rt::record_matmul(g, op, rt::element_range(a, a_element, 0, ab),
                    rt::element_range(b, b_element, 0, bn), rt::element_range(c, map, 0, mn),
                    &used);
  return rt::matmul_flops(op) * 1e-9 / median_seconds(repeats, [&] { g.run(); });
}

// Times every variant with the default and the tuned configuration (once where they agree).
void time_variants(rt::Context& ctx, const rt::MatmulTuning& tuning, int repeats,
                   std::vector<VariantRow>& rows) {
  const rt::MatmulConfig fallback = rt::matmul_config_for(ctx.device());
  for (VariantRow& row : rows) {
    const rt::MatmulConfig& tuned = tuning.config_for(row.op);
    row.default_gflops = variant_gflops(ctx, row, fallback, repeats);
    row.tuned_gflops = tuned.describe() == fallback.describe()
                           ? row.default_gflops
                           : variant_gflops(ctx, row, tuned, repeats);
  }
}

std::string tuning_source(const rt::MatmulTuning& tuning, double seconds) {
  char text[64];
  std::snprintf(text, sizeof text, "measured now in %.1f s", seconds);
  return tuning.from_cache ? "read from the cache" : text;
}

void print_variants_json(const rt::MatmulTuning& tuning, double seconds, double ceiling,
                         const std::vector<VariantRow>& rows) {
  std::printf(", \"tuned_config\": %s, \"tuning\": %s, \"variants_ceiling_gflops\": %.3f, "
              "\"variants\": [",
              json_string(tuning.overall.describe()).c_str(),
              json_string(tuning_source(tuning, seconds)).c_str(), ceiling);
  for (std::size_t i = 0; i < rows.size(); ++i)
    std::printf(
        "%s\n  {\"name\": %s, \"default_gflops\": %.3f, \"default_fraction_of_ceiling\": "
        "%.4f, \"tuned_gflops\": %.3f, \"tuned_fraction_of_ceiling\": %.4f}",
        i ? "," : "", json_string(rows[i].name).c_str(), rows[i].default_gflops,
        rows[i].default_gflops / ceiling, rows[i].tuned_gflops, rows[i].tuned_gflops / ceiling);
  std::printf("\n]");
}

void print_variants_text(const rt::MatmulTuning& tuning, double seconds, double ceiling,
                         const std::vector<VariantRow>& rows) {
  std::printf("\ntuned config  %s (%s)\n", tuning.overall.describe().c_str(),
              tuning_source(tuning, seconds).c_str());
  for (std::size_t cls = 0; cls < tuning.per_class.size(); ++cls)
    if (tuning.per_class[cls])
      std::printf("  for %s: %s\n", rt::transpose_class_name(cls),
                  tuning.per_class[cls]->describe().c_str());
  std::printf("device FMA ceiling measured again before these rows: %.2f GFLOP/s\n", ceiling);
  std::printf("\n%-38s %18s %18s\n", "variant (M x K x N)", "default", "tuned");
  for (const VariantRow& r : rows) {
    const std::string shape = oanet::detail::concat(r.op.m, "x", r.op.k, "x", r.op.n);
    std::printf("%-38s %7.2f GF/s %5.1f%% %7.2f GF/s %5.1f%%   %s\n", r.name, r.default_gflops,
                100.0 * r.default_gflops / ceiling, r.tuned_gflops,
                100.0 * r.tuned_gflops / ceiling, shape.c_str());
  }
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
  std::printf("\n]");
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
  unsigned texels = 0;
  int used = 0;
  const int fields = std::sscanf(text.c_str(), "%u,%u,%u,%u,%u%n,%u%n", &c.wg_x, &c.wg_y, &c.tm,
                                 &c.tn, &c.bk, &used, &texels, &used);
  if (fields < 5 || texels > 1 || static_cast<std::size_t>(used) != text.size())
    throw UsageError("oanet bench matmul: --tiles wants wg_x,wg_y,tm,tn,bk[,texels] (e.g. "
                     "16,8,4,4,0 or 8,1,32,16,0,1), got '" + text + "'");
  c.texels = texels == 1;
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
             "matmul tile configuration wg_x,wg_y,tm,tn,bk[,texels] (bk 0 = register-blocked; "
             "texels 1 = operands read as uniform texel buffers), or auto");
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
  rt::MatmulTuningOptions tuning_options;
  tuning_options.shapes = tuning_shapes();
  const auto tuning_start = Clock::now();
  const rt::MatmulTuning tuning = rt::tuned_matmul_config(ctx, tuning_options);
  const double tuning_seconds = std::chrono::duration<double>(Clock::now() - tuning_start).count();
  // The ceiling again, next to the rows it scales (a shared machine's load drifts in seconds).
  const double variants_ceiling = device_ceiling_gflops(ctx, o.repeats);
  std::vector<VariantRow> rows = variant_rows(ctx.device());
  time_variants(ctx, tuning, o.repeats, rows);
  if (o.json) {
    print_json(ctx, config, other, ceiling, results, o.repeats);
    print_variants_json(tuning, tuning_seconds, variants_ceiling, rows);
    std::printf("}\n");
  } else {
    print_text(ctx, config, other, ceiling, results, o.repeats);
    print_variants_text(tuning, tuning_seconds, variants_ceiling, rows);
  }
  return kExitOk;
}

}  // namespace oanet::cli
