// `oanet check-parity FIXTURE.h5`: runs the model a parity fixture describes (every size from its
// /config) on its batch and compares each group with the fixture's float64 answers
// (host/reference/parity.h). Exit status 0 only if every group passes.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "backends/vulkan_parity.h"
#include "host/core/json_text.h"
#include "host/cpu/fast_cpu_backend.h"
#include "host/reference/parity.h"
#include "host/reference/parity_noise_floor.h"
#include "host/reference/reference_parity.h"
#include "layers/precision.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"

namespace oanet::cli {
namespace {

using reference::ParityGroup;

// Errors span many decades: exponent form, seven significant digits (the table shows four).
std::string scientific(double x) { return json_number(x, "%.6e"); }

const char* verdict(const ParityGroup& g) {
  return !g.compared ? "n/a" : g.passed ? "pass" : "FAIL";
}

// The group's largest error over the one-ulp draws; NaN when none were run.
double floor_of(const reference::ParityNoiseFloor& floor, const std::string& group) {
  const auto it = floor.largest.find(group);
  return it == floor.largest.end() ? NAN : it->second;
}

// How check-parity runs: the CPU reference in float (its default here: parity is what it is for)
// or double, or the fast CPU network; or the Vulkan network in one of its modes, exact by default
// here (parity is what that mode is for).
struct ParityMode {
  std::string name;                                         // the precision, as printed
  std::optional<layers::Precision> vulkan;                  // set on Vulkan
  layers::CpuPrecision cpu = layers::CpuPrecision::kFloat;  // on the CPU
  reference::ParityPrecision judged;                        // the rule the groups are held to
};

// Throws layers::PrecisionUnsupported for a precision |device| does not run.
ParityMode parity_mode(const std::string& device, const std::string& precision) {
  using reference::ParityPrecision;
  if (device == "cpu") {
    const layers::CpuPrecision p = layers::cpu_precision(precision, layers::CpuPrecision::kFloat);
    return {
        layers::precision_name(p), std::nullopt, p,
        p == layers::CpuPrecision::kDouble ? ParityPrecision::kDouble : ParityPrecision::kFloat};
  }
  const layers::Precision p = layers::vulkan_precision(precision, layers::Precision::kExact);
  return {layers::precision_name(p), p, layers::CpuPrecision::kFloat,
          p == layers::Precision::kHalf ? ParityPrecision::kHalf : ParityPrecision::kFloat};
}

// The rule each group is judged by (host/reference/parity.h), in words.
std::string tolerance_rule(reference::ParityPrecision judged) {
  using namespace reference;  // NOLINT: the kParity* constants
  if (judged == ParityPrecision::kDouble)
    return oanet::detail::concat(kParityDoubleTolerance, " relative");
  const std::string rule =
      oanet::detail::concat(kParityFloatFactor, " x the published code's float32 error, at least ");
  if (judged != ParityPrecision::kHalf) return oanet::detail::concat(rule, kParityFloatFloor);
  return oanet::detail::concat(kParityHalfScale, " (2^-11 / 2^-24) x ", rule,
                               kParityHalfScale * kParityFloatFloor);
}

void print_table(const reference::ParityFixture& f, const std::string& device,
                 const ParityMode& mode, const std::vector<ParityGroup>& groups,
                 const reference::ParityNoiseFloor& floor) {
  const ModelConfig& c = f.config;
  std::printf("fixture   %s\n", f.path.c_str());
  std::printf(
      "model     net_depth %d, iter_num %d, channels %d, clusters %d, side channels %d; "
      "batch %lld x %lld points\n",
      c.net_depth, c.iter_num, c.net_channels, c.clusters, c.side_channels,
      static_cast<long long>(f.batch.batch), static_cast<long long>(f.batch.points));
  std::printf("run       device %s, precision %s; tolerance %s\n\n", device.c_str(),
              mode.name.c_str(), tolerance_rule(mode.judged).c_str());
  const bool with_floor = floor.draws > 0;
  std::printf("%-38s %12s %14s %12s%s  %s\n", "group", "error", "published f32", "tolerance",
              with_floor ? "  1-ulp floor" : "", "result");
  int failed = 0, within_floor = 0;
  for (const ParityGroup& g : groups) {
    const double floor_error = floor_of(floor, g.name);
    const bool at_floor = with_floor && !g.passed && g.error <= floor_error;
    std::printf("%-38s %12.3e %14.3e %12.3e", g.name.c_str(), g.error, g.published_float32_error,
                g.tolerance);
    if (with_floor) std::printf(" %12.3e", floor_error);
    std::printf("  %s%s\n", verdict(g), at_floor ? " (within the 1-ulp floor)" : "");
    failed += !g.passed;
    within_floor += at_floor;
  }
  if (with_floor) {
    std::printf(
        "\n1-ulp floor: the largest error of %d runs of the CPU reference in double with "
        "every parameter one ulp away (random direction): what one float32 rounding of "
        "the model already costs.\n",
        floor.draws);
  }
  if (within_floor > 0) {
    std::printf(
        "%d failing group%s within the floor: float32 rounding alone lands there, so the "
        "3x rule is met or missed by the luck of the rounding.\n",
        within_floor, within_floor == 1 ? " is" : "s are");
  }
  if (failed == 0)
    std::printf("\nall %zu groups pass\n", groups.size());
  else
    std::printf("\n%d of %zu groups fail\n", failed, groups.size());
}

void print_json(const reference::ParityFixture& f, const std::string& device,
                const std::string& precision, const std::vector<ParityGroup>& groups,
                const reference::ParityNoiseFloor& floor) {
  std::printf("{\"fixture\": %s, \"device\": %s, \"precision\": %s, \"passed\": %s, \"groups\": [",
              json_string(f.path).c_str(), json_string(device).c_str(),
              json_string(precision).c_str(), reference::all_passed(groups) ? "true" : "false");
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const ParityGroup& g = groups[i];
    std::printf(
        "%s\n  {\"name\": %s, \"error\": %s, \"published_float32_error\": %s, "
        "\"tolerance\": %s, \"one_ulp_floor\": %s, \"compared\": %s, \"passed\": %s}",
        i ? "," : "", json_string(g.name).c_str(), scientific(g.error).c_str(),
        scientific(g.published_float32_error).c_str(), scientific(g.tolerance).c_str(),
        scientific(floor_of(floor, g.name)).c_str(), g.compared ? "true" : "false",
        g.passed ? "true" : "false");
  }
  std::printf("\n]}\n");
}

// What `oanet check-parity` is configured by; the initializers are the defaults.
struct CheckParityOptions {
  std::string fixture;
  std::string device = "cpu";
  std::string precision;  // empty: the device's default (CPU float, Vulkan exact)
  int noise_floor_draws = 0;
  bool json = false;
};

void declare_options(CLI::App& app, CheckParityOptions& o) {
  app.add_option("FIXTURE.h5", o.fixture, "a file of the ../shared/fixtures/oanet-parity layout")
      ->required();
  add_option(app, "device", o.device, "cpu | vulkan")->check(CLI::IsMember({"cpu", "vulkan"}));
  add_option(app, "precision", o.precision,
             "CPU: float (default: the CPU reference) | double | fast (the fast CPU network); "
             "Vulkan: exact (default; float is an error there) | fast | half (judged by the "
             "float rule x 8192, the ratio of the unit roundoffs)")
      ->check(CLI::IsMember(layers::precision_choices()));
  add_option(app, "noise-floor", o.noise_floor_draws,
             "also run the CPU reference in double this many times with every parameter one "
             "ulp away, and show each group's largest error (what float32 rounding alone costs)")
      ->check(at_least(0));
  add_flag(app, "json", o.json, "print the groups as JSON");
}

}  // namespace

int cmd_check_parity(const Args& args) {
  CLI::App app(
      "Run the model a parity fixture describes and compare every group with its "
      "float64 answers.",
      "oanet check-parity");
  configure_command(app);
  CheckParityOptions o;
  declare_options(app, o);
  if (!parse_command_line(app, args)) return kExitOk;
  const std::string& device = o.device;
  const ParityMode mode = parity_mode(device, o.precision);

  const reference::ParityFixture fixture = reference::ParityFixture::load(o.fixture);
  cpu::FastCpuBackend fast(fixture.config);
  const reference::ParityRun run =
      mode.vulkan ? backends::run_vulkan_parity(fixture, *mode.vulkan)
      : mode.cpu == layers::CpuPrecision::kDouble ? reference::run_reference_parity<double>(fixture)
      : mode.cpu == layers::CpuPrecision::kFast   ? reference::run_backend_parity(fast, fixture)
                                                  : reference::run_reference_parity<float>(fixture);
  const std::vector<ParityGroup> groups = reference::compare_parity(fixture, run, mode.judged);
  const reference::ParityNoiseFloor floor =
      o.noise_floor_draws > 0 ? reference::parity_noise_floor(fixture, o.noise_floor_draws)
                              : reference::ParityNoiseFloor{};
  if (o.json)
    print_json(fixture, device, mode.name, groups, floor);
  else
    print_table(fixture, device, mode, groups, floor);
  return reference::all_passed(groups) ? kExitOk : kExitFailed;
}

}  // namespace oanet::cli
