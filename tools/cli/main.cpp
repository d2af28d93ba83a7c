// oanet: the command-line tool. The only place that catches errors and chooses exit codes.
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/option_error.h"
#include "base/version.h"
#include "host/parallel/communicator.h"
#include "runtime/errors.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/exit_codes.h"
#include "tools/cli/mpi_ranks.h"

namespace {

struct Command {
  const char* name;
  int (*run)(const oanet::cli::Args&);
  const char* summary;
};

const std::vector<Command> kCommands = {
    {"devices", oanet::cli::cmd_devices, "list Vulkan devices with their limits (--json)"},
    {"tune", oanet::cli::cmd_tune, "measure and cache the matmul configuration of the device"},
    {"bench", oanet::cli::cmd_bench,
     "benchmarks: matmul (Vulkan vs Eigen, device ceiling), model (--device cpu|vulkan|all)"},
    {"check-parity", oanet::cli::cmd_check_parity,
     "compare the model with a parity fixture of the published code (--precision double)"},
    {"synth", oanet::cli::cmd_synth, "write a synthetic data set in the OANet HDF5 layout"},
    {"dump", oanet::cli::cmd_dump, "SIFT matches of real image pairs with ground truth -> HDF5"},
    {"stats", oanet::cli::cmd_stats,
     "statistics of dumps: outliers, ratio/mutual, noise, geometry"},
    {"eval", oanet::cli::cmd_eval, "published evaluation: mAP@5/10/20, P/R/F, RANSAC baseline"},
    {"train", oanet::cli::cmd_train, "train OANet (published defaults, --resume, --compare-cpu)"},
    {"match", oanet::cli::cmd_match,
     "match two images (or --pairs): SIFT, OANet scores and inliers, E/F, R and t"},
    {"colmap-compare", oanet::cli::cmd_colmap_compare,
     "a COLMAP model's relative poses against ground-truth pairs (--json)"},
    {"colmap-verify", oanet::cli::cmd_colmap_verify,
     "verify a COLMAP database's matches with OANet, for colmap mapper"},
    {"demo", oanet::cli::cmd_demo, "the main job: synthesize, train, evaluate vs RANSAC, plot"},
};

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: oanet <command> [options]    (oanet <command> --help for its options)\n\n"
               "OANet two-view correspondence network on any Vulkan device, with a CPU reference.\n"
               "oanet --version prints the version and the git commit.\n"
               "\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-14s %s\n", c.name, c.summary);
}

// The flag of an option-struct field a library error names (base/option_error.h).
// The commands that run as ranks under mpirun (docs/parallel.md); any other would run R times.
bool runs_as_ranks(const char* command, const oanet::cli::Args& args) {
  return !std::strcmp(command, "train") ||
         (!std::strcmp(command, "bench") && !args.empty() && args[0] == "train-parallel");
}

int run(const Command& c, const oanet::cli::Args& args) {
  using namespace oanet::cli;
  try {
    if (world().size() > 1 && !runs_as_ranks(c.name, args))
      throw UsageError(std::string("oanet ") + c.name +
                       " runs as one process; under mpirun only train and bench train-parallel "
                       "run as ranks");
    return c.run(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitUsage;
  } catch (const oanet::OptionError& e) {  // a value no backend runs, or the device lacks
    std::fprintf(stderr, "oanet %s: %s: %s\n", c.name, flag_of(e.field()).c_str(), e.what());
    return kExitUsage;
  } catch (const oanet::parallel::RankFailure& e) {
    std::fprintf(stderr, "oanet %s: error: %s\n", c.name, e.what());
    return kExitRankFailed;
  } catch (const oanet::rt::DeviceUnavailable& e) {  // DeviceLost included
    std::fprintf(stderr, "oanet %s: no usable Vulkan device: %s\n", c.name, e.what());
    return kExitNoDevice;
  } catch (const oanet::rt::OutOfDeviceMemory& e) {  // the sizes asked for more than it holds
    std::fprintf(stderr, "oanet %s: error: out of device memory: %s\n", c.name, e.what());
    return kExitBadInput;
  } catch (const oanet::rt::VulkanError& e) {  // the device failed what it was given
    std::fprintf(stderr, "oanet %s: the Vulkan device failed: %s\n", c.name, e.what());
    return kExitNoDevice;
  } catch (const oanet::Error& e) {
    std::fprintf(stderr, "oanet %s: error: %s\n", c.name, e.what());
    return kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that cannot be made or written (under a file, read-only, full).
    std::fprintf(stderr, "oanet %s: error: %s\n", c.name, e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "oanet %s: internal error: %s\n", c.name, e.what());
    return kExitFailed;
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace oanet::cli;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    print_usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? kExitUsage : kExitOk;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::puts(oanet::version_text().c_str());
    return kExitOk;
  }
  const Args args(argv + 2, argv + argc);
  for (const Command& c : kCommands) {
    if (std::strcmp(argv[1], c.name) != 0) continue;
    try {
      start_ranks();
    } catch (const oanet::Error& e) {
      std::fprintf(stderr, "oanet %s: error: %s\n", c.name, e.what());
      return kExitUsage;
    }
    std::fflush(stdout);
    return end_ranks(run(c, args));
  }
  std::fprintf(stderr, "oanet: unknown command '%s'\n\n", argv[1]);
  print_usage(stderr);
  return kExitUsage;
}
