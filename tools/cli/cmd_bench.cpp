// `oanet bench matmul|model|train-parallel [options]`: the benchmarks (tools/cli/bench.h) as subcommands.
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
  BenchTrainParallelOptions parallel;
  const CLI::App* matmul_command = add_bench_matmul_command(app, matmul);
  const CLI::App* model_command = add_bench_model_command(app, model);
  add_bench_train_parallel_command(app, parallel);
  if (!parse_command_line(app, args)) return kExitOk;
  if (matmul_command->parsed()) return run_bench_matmul(matmul);
  return model_command->parsed() ? run_bench_model(model) : run_bench_train_parallel(parallel);
}

}  // namespace oanet::cli
