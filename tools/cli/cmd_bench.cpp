// `oanet bench matmul|model [options]`: the benchmarks (tools/cli/bench.h) as subcommands.
#include "tools/cli/args.h"
#include "tools/cli/bench.h"

namespace oanet::cli {

int cmd_bench(const Args& args) {
  CLI::App app("Benchmarks: medians, GFLOP/s, the device ceiling and peak memory, the CPU and the "
               "GPU in the same run (oanet bench <what> --help).",
               "oanet bench");
  configure_command(app);
  app.require_subcommand(1);
  BenchMatmulOptions matmul;
  BenchModelOptions model;
  const CLI::App* matmul_command = add_bench_matmul_command(app, matmul);
  add_bench_model_command(app, model);
  if (!parse_command_line(app, args)) return kExitOk;
  return matmul_command->parsed() ? run_bench_matmul(matmul) : run_bench_model(model);
}

}  // namespace oanet::cli
