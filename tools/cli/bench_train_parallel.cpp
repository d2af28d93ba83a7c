// `oanet bench train-parallel`: training steps of one global batch on the ranks of
// `mpirun -np R oanet bench train-parallel` (one rank without mpirun), with the time rank 0
// spends in collectives (docs/parallel.md, docs/PERFORMANCE.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "backends/bench_inputs.h"
#include "host/core/json_text.h"
#include "host/train/parameter_init.h"
#include "tools/cli/args.h"
#include "tools/cli/bench.h"
#include "tools/cli/exit_codes.h"
#include "tools/cli/mpi_ranks.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {
namespace {

struct StepFigures {
  double step_s = 0;        // median wall time of a step
  double collective_s = 0;  // rank 0's time in collectives per step (waiting included)
  double mib_sent = 0;      // rank 0's bytes sent per step
  std::int64_t collectives = 0;
};

StepFigures time_steps(ModelBackend& backend, const Batch& batch, int steps,
                       parallel::Communicator& ranks) {
  const LossConfig loss;
  const AdamConfig adam;
  backend.train_step(batch, 0, loss, adam);  // warm-up: recording, pipelines
  const parallel::CollectiveStats before = ranks.stats();
  std::vector<double> wall;
  for (int i = 0; i < steps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    backend.train_step(batch, i + 1, loss, adam);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const parallel::CollectiveStats after = ranks.stats();
  std::sort(wall.begin(), wall.end());
  StepFigures f;
  f.step_s = wall[wall.size() / 2];
  f.collective_s = (after.seconds - before.seconds) / steps;
  f.mib_sent = double(after.bytes_sent - before.bytes_sent) / steps / (1 << 20);
  f.collectives = (after.calls - before.calls) / steps;
  return f;
}

}  // namespace

CLI::App* add_bench_train_parallel_command(CLI::App& bench, BenchTrainParallelOptions& o) {
  CLI::App& app = *bench.add_subcommand(
      "train-parallel",
      "Data-parallel training steps: run it as `mpirun -np R oanet bench train-parallel` (one "
      "rank without mpirun); rank 0 prints steps/s, pairs/s of the global batch and the share of "
      "a step in collectives.");
  configure_command(app);
  add_option(app, "batch", o.batch, "global batch, a multiple of the rank count")
      ->check(at_least(1));
  add_option(app, "points", o.points, "correspondences per pair")->check(at_least(1));
  add_option(app, "steps", o.steps, "timed steps (median), after one warm-up")->check(at_least(1));
  add_device_option(app, o.device);
  add_rank_options(app, o.ranks, o.reduction);
  add_model_options(app, o.model);
  add_flag(app, "json", o.json, "print the figures as JSON");
  return &app;
}

int run_bench_train_parallel(BenchTrainParallelOptions o) {
  parallel::Communicator& ranks =
      ranks_for("oanet bench train-parallel", o.ranks, o.reduction, o.batch, "--batch");
  if (o.device.name == "auto") o.device.name = "vulkan";  // the point is the Vulkan path
  backends::BackendSelection selection = backends::make_backend_for_ranks(o.device, o.model, ranks);
  ModelBackend& backend = *selection.backend;
  const ModelState<float> state = initial_model_state(o.model, 0);
  backend.set_state(state);
  AdamState adam;
  adam.m.assign(state.parameters.size(), 0.0f);
  adam.v.assign(state.parameters.size(), 0.0f);
  backend.set_adam_state(adam);
  const StepFigures f =
      time_steps(backend, backends::bench_batch(o.batch, o.points, 0), o.steps, ranks);
  if (!ranks.root()) return kExitOk;
  const double share = f.step_s > 0 ? f.collective_s / f.step_s : 0;
  if (o.json) {
    std::printf("{\"ranks\": %d, \"batch\": %lld, \"points\": %lld, \"device\": %s, "
                "\"reduction\": %s, \"step_s\": %s, \"steps_per_s\": %s, \"pairs_per_s\": %s, "
                "\"collective_s\": %s, \"collective_share\": %s, \"collectives_per_step\": %lld, "
                "\"mib_sent_per_step\": %s}\n",
                ranks.size(), static_cast<long long>(o.batch), static_cast<long long>(o.points),
                json_string(backend.name()).c_str(), json_string(o.reduction).c_str(),
                json_number(f.step_s).c_str(), json_number(1 / f.step_s).c_str(),
                json_number(o.batch / f.step_s).c_str(), json_number(f.collective_s).c_str(),
                json_number(share).c_str(), static_cast<long long>(f.collectives),
                json_number(f.mib_sent).c_str());
    return kExitOk;
  }
  std::printf("%s\n", selection.note.c_str());
  std::printf("%d rank(s), global batch %lld × N %lld, reduction %s: step %.3f s, %.2f steps/s, "
              "%.1f pairs/s\n",
              ranks.size(), static_cast<long long>(o.batch), static_cast<long long>(o.points),
              o.reduction.c_str(), f.step_s, 1 / f.step_s, o.batch / f.step_s);
  std::printf("rank 0 in collectives: %.3f s a step (%.1f %%, waiting for other ranks included), "
              "%lld collectives, %.2f MiB sent\n",
              f.collective_s, 100 * share, static_cast<long long>(f.collectives), f.mib_sent);
  return kExitOk;
}

}  // namespace oanet::cli
