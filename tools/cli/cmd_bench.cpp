// `oanet bench <what> [options]`: dispatches to the benchmark named by the first argument.
#include <cstdio>
#include <string>

#include "tools/cli/args.h"
#include "tools/cli/bench.h"

namespace oanet::cli {

int cmd_bench(const Args& args) {
  const std::string usage =
      "usage: oanet bench matmul|model [options]   (oanet bench <what> --help)\n"
      "  matmul   Vulkan matmul vs Eigen on the CPU, and the device's FMA ceiling\n"
      "  model    the whole model's forward and forward+backward time (--device cpu)";
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    if (args.empty()) throw UsageError(usage);
    std::puts(usage.c_str());
    return kExitOk;
  }
  const Args rest(args.begin() + 1, args.end());
  if (args[0] == "matmul") return run_bench_matmul(rest);
  if (args[0] == "model") return run_bench_model(rest);
  throw UsageError("oanet bench: unknown benchmark '" + args[0] + "'\n" + usage);
}

}  // namespace oanet::cli
