// `oanet tune`: measures the matmul configurations of the selected Vulkan device on the network's
// products now (runtime/matmul_tuner.h, layers/matmul_shapes.h), replaces its entry in the cache
// that every later run reads, and prints what was measured and chosen.
#include <cstdio>
#include <string>
#include <vector>

#include "host/core/config.h"
#include "host/core/json_text.h"
#include "layers/matmul_shapes.h"
#include "runtime/context.h"
#include "runtime/matmul_tuner.h"
#include "runtime/matmul_tuning_cache.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/exit_codes.h"

namespace oanet::cli {
namespace {

std::string shape_name(const rt::MatmulOp& op) {
  return std::to_string(op.m) + "x" + std::to_string(op.k) + "x" + std::to_string(op.n) + " " +
         rt::transpose_class_name(rt::transpose_class(op));
}

// One row per timed configuration: its description and GFLOP/s on each shape.
void print_timings(const std::vector<rt::MatmulCandidateTiming>& timings) {
  for (const rt::MatmulCandidateTiming& c : timings) {
    std::printf("%-60s", c.config.describe().c_str());
    for (double g : c.gflops) std::printf(" %18.2f", g);
    std::printf("\n");
  }
}

void print_text(const rt::DeviceInfo& device, const rt::MatmulTuning& t, const std::string& path) {
  std::printf("device  %s\ncache   %s\n\n%-60s", device.name.c_str(), path.c_str(), "candidate");
  for (const rt::MatmulOp& op : t.shapes) std::printf(" %18s", shape_name(op).c_str());
  std::printf("   GFLOP/s\n");
  print_timings(t.candidates);
  if (!t.float16_products.empty()) {
    std::printf("\n%-60s", "half forward (float16 B and C, a bias)");
    for (const rt::MatmulOp& op : t.shapes)
      if (rt::transpose_class(op) == 0) std::printf(" %18s", shape_name(op).c_str());
    std::printf("   GFLOP/s\n");
    print_timings(t.float16_products);
  }
  std::printf("\nchosen  %s\n", t.overall.describe().c_str());
  for (std::size_t cls = 0; cls < t.per_class.size(); ++cls)
    if (t.per_class[cls])
      std::printf("        %s: %s\n", rt::transpose_class_name(cls),
                  t.per_class[cls]->describe().c_str());
}

// A JSON array of {"config", "gflops"} objects.
void print_json_timings(const std::vector<rt::MatmulCandidateTiming>& timings) {
  std::printf("[");
  for (std::size_t i = 0; i < timings.size(); ++i) {
    std::printf("%s\n  {\"config\": %s, \"gflops\": [", i ? "," : "",
                json_string(timings[i].config.describe()).c_str());
    for (std::size_t s = 0; s < timings[i].gflops.size(); ++s)
      std::printf("%s%s", s ? ", " : "", json_number(timings[i].gflops[s]).c_str());
    std::printf("]}");
  }
  std::printf("\n]");
}

void print_json(const rt::DeviceInfo& device, const rt::MatmulTuning& t, const std::string& path) {
  std::printf("{\"device\": %s, \"cache\": %s, \"chosen\": %s, \"per_class\": {",
              json_string(device.name).c_str(), json_string(path).c_str(),
              json_string(t.overall.describe()).c_str());
  bool first = true;
  for (std::size_t cls = 0; cls < t.per_class.size(); ++cls) {
    if (!t.per_class[cls]) continue;
    std::printf("%s%s: %s", first ? "" : ", ", json_string(rt::transpose_class_name(cls)).c_str(),
                json_string(t.per_class[cls]->describe()).c_str());
    first = false;
  }
  std::printf("}, \"shapes\": [");
  for (std::size_t i = 0; i < t.shapes.size(); ++i)
    std::printf("%s%s", i ? ", " : "", json_string(shape_name(t.shapes[i])).c_str());
  std::printf("], \"candidates\": ");
  print_json_timings(t.candidates);
  // Where the device has cooperative-matrix fragments: half mode's forward product on the A·B
  // shapes, with the chosen tiles and with the cooperative kernel (empty elsewhere).
  std::printf(", \"float16_products\": ");
  print_json_timings(t.float16_products);
  std::printf("}\n");
}

}  // namespace

int cmd_tune(const Args& args) {
  CLI::App app(
      "Measure the matmul configurations of the selected Vulkan device (OANET_DEVICE) on the "
      "network's products and cache the fastest for every later run. The first run on a device "
      "(or driver version) tunes by itself; this re-measures, e.g. after a run on a busy "
      "machine.",
      "oanet tune");
  configure_command(app);
  ModelConfig model;
  std::uint32_t points = 2000;
  bool json = false;
  add_option(app, "net_channels", model.net_channels, "channels C of the products")
      ->check(at_least(1));
  add_option(app, "clusters", model.clusters, "clusters K of the products")->check(at_least(1));
  add_option(app, "points", points, "points N per sample of the products")->check(at_least(1));
  add_flag(app, "json", json, "print JSON instead of text");
  if (!parse_command_line(app, args)) return kExitOk;
  rt::Context ctx;  // throws DeviceUnavailable: exit code 4
  rt::MatmulTuningOptions options;
  options.shapes = layers::network_matmul_shapes(model, points);
  options.force = true;
  const rt::MatmulTuning tuning = rt::tuned_matmul_config(ctx, options);
  const std::string path = rt::matmul_tuning_cache_path();
  if (json) {
    print_json(ctx.device(), tuning, path);
  } else {
    print_text(ctx.device(), tuning, path);
  }
  return kExitOk;
}

}  // namespace oanet::cli
