// oanet demo: the whole job on built-in defaults, in a few minutes on a 2-core machine. Synthesizes
// train/val/test sets, trains a small OANet on the best available device with --compare-cpu,
// evaluates the trained and the untrained model against the RANSAC-only baseline on the test set,
// prints the table and writes the plots into the output folder.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "backends/backend_factory.h"
#include "host/core/checkpoint.h"
#include "host/data/synthetic_pairs.h"
#include "host/eval/eval_report.h"
#include "host/train/match_visualization.h"
#include "host/train/model_evaluation.h"
#include "host/train/parameter_init.h"
#include "host/train/trainer.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"
#include "tools/cli/shared_options.h"
#include "tools/cli/training_console.h"

namespace oanet::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::string in_dir(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

void synthesize(const std::string& path, std::int64_t pairs, std::int64_t points,
                std::uint64_t seed) {
  SynthOptions o = easy_synth_options();  // a quick showcase: a set a few minutes learn
  o.pairs = pairs;
  o.points = points;
  o.min_points = points * 3 / 4;  // varying N, so batches are cropped as in real training
  o.seed = seed;
  o.validate();
  ProgressBar bar("synth " + std::filesystem::path(path).filename().string(), pairs, "pairs");
  write_synthetic_dataset(o, path, [&](std::int64_t done, std::int64_t) { bar.update(done); });
  bar.finish();
}

EvalReport evaluate(ModelBackend& backend, const Dataset& test, double geod_th,
                    const std::string& label) {
  ProgressBar bar("eval " + label, test.size(), "pairs");
  EvalReport report = evaluate_model(backend, test, geod_th,
                                     [&](std::int64_t done, std::int64_t) { bar.update(done); });
  bar.finish();
  return report;
}

// The test pair whose outlier fraction is nearest 50%: the figure shows both kinds of match.
std::int64_t pair_to_draw(const Dataset& test, double geod_th) {
  std::int64_t best = 0;
  double best_gap = 2;
  for (std::int64_t i = 0; i < test.size(); ++i) {
    const Sample s = test.pair(i);
    std::int64_t inliers = 0;
    for (float y : s.ys) inliers += y < geod_th;
    const double gap = std::abs(static_cast<double>(inliers) / s.points - 0.5);
    if (gap < best_gap) best_gap = gap, best = i;
  }
  return best;
}

// The demo's run: the published topology, narrower, and a schedule that finishes in minutes on
// two cores (the published lr 1e-3 is tuned for 500000 steps; the demo has 200).
TrainOptions demo_training() {
  TrainOptions o;
  o.model.net_channels = 32;
  o.model.clusters = 16;
  o.batch_size = 8;
  o.adam.lr = 3e-3;
  o.iterations = 200;
  o.compare_every = 50;
  return o;
}

// The demo checks the Vulkan network against the CPU reference: auto takes any Vulkan device.
backends::DeviceChoice demo_device() {
  backends::DeviceChoice device;
  device.auto_prefers_vulkan = true;
  return device;
}

// What `oanet demo` is configured by; the initializers are the defaults.
struct DemoOptions {
  std::string out = "oanet-demo";
  backends::DeviceChoice device = demo_device();
  std::int64_t train_pairs = 400, val_pairs = 24, test_pairs = 50;
  std::int64_t points = 128;  // the maximum; N varies down to 3/4
  TrainOptions training = demo_training();
};

void declare_options(CLI::App& app, DemoOptions& o) {
  add_option(app, "out", o.out, "output folder (data, checkpoints, logs, plots, reports)");
  add_device_option(app, o.device);
  add_step_options(app, o.training);
  add_option(app, "train-pairs", o.train_pairs, "synthetic training pairs");
  add_option(app, "val-pairs", o.val_pairs, "synthetic validation pairs");
  add_option(app, "test-pairs", o.test_pairs, "synthetic test pairs");
  add_option(app, "points", o.points,
             "correspondences per pair (the maximum; N varies down to 3/4)");
  add_model_options(app, o.training.model);
  add_compare_options(app, o.training);
  add_option(app, "seed", o.training.seed, "seed of the data, the weights and the data order");
}

}  // namespace

int cmd_demo(const Args& args) {
  CLI::App app(
      "The whole job on built-in defaults: synthesize train/val/test sets, train a small "
      "OANet on the best available device with --compare-cpu, evaluate it and the "
      "untrained model against the RANSAC-only baseline, print the table, write plots.",
      "oanet demo");
  configure_command(app);
  DemoOptions demo;
  declare_options(app, demo);
  if (!parse_command_line(app, args)) return kExitOk;
  apply_compare_default(app, demo.device, demo.training);
  const Clock::time_point start = Clock::now();
  const std::string& out = demo.out;
  std::filesystem::create_directories(in_dir(out, "data"));

  TrainOptions& o = demo.training;
  o.train_sets = {{in_dir(out, "data/train.h5")}};
  o.val_path = in_dir(out, "data/val.h5");
  const std::string test_path = in_dir(out, "data/test.h5");
  o.out_dir = in_dir(out, "train");
  o.val_interval = std::max<std::int64_t>(1, o.iterations / 4);
  o.save_interval = o.val_interval;
  // Early enough that the geometry term trains for most of the run, late enough that the
  // classification has found inliers first (the published 20000 of 500000 is 4%).
  o.loss.loss_essential_init_iter = static_cast<int>(o.iterations / 4);
  check_options("oanet demo", [&] { o.validate(); });

  std::printf("oanet demo: writing everything to %s\n", out.c_str());
  synthesize(o.train_sets[0].path, demo.train_pairs, demo.points, o.seed * 3 + 1);
  synthesize(o.val_path, demo.val_pairs, demo.points, o.seed * 3 + 2);
  synthesize(test_path, demo.test_pairs, demo.points, o.seed * 3 + 3);
  const Dataset test(test_path);
  const double geod_th = o.loss.obj_geod_th;

  backends::BackendSelection selection = backends::make_backend(demo.device, o.model);
  std::printf("model: C=%d, K=%d, depth %d, %d stages; %lld steps of %lld pairs on %s\n",
              o.model.net_channels, o.model.clusters, o.model.net_depth, o.model.stages(),
              static_cast<long long>(o.iterations), static_cast<long long>(o.batch_size),
              selection.note.c_str());

  selection.backend->set_state(initial_model_state(o.model, o.seed));
  const EvalReport untrained = evaluate(*selection.backend, test, geod_th, "untrained");

  Trainer trainer(o, std::move(selection.backend),
                  o.compare_every > 0 ? backends::make_cpu_backend(o.model) : nullptr);
  TrainingSummary summary;
  const std::string restart = "oanet demo with the same options (it trains afresh; the run in " +
                              o.out_dir +
                              " continues with oanet train --resume and the demo's "
                              "data and model options)";
  if (const int rc = run_training(trainer, summary, restart); rc != kExitOk) return rc;

  trainer.backend().set_state(load_checkpoint(summary.best_checkpoint).state);
  const EvalReport trained = evaluate(trainer.backend(), test, geod_th, "trained");

  std::printf("\n%s",
              format_comparison_table({{"untrained", &untrained}, {"trained", &trained}}).c_str());
  write_eval_report_json(untrained, in_dir(out, "eval_untrained.json"));
  write_eval_report_json(trained, in_dir(out, "eval_trained.json"));

  const std::int64_t shown = pair_to_draw(test, geod_th);
  const PairPrediction prediction = predict_pair(trainer.backend(), test.pair(shown));
  const std::string matches_png = in_dir(out, "matches.png");
  write_match_visualization(test.record(shown), prediction.logits, geod_th,
                            "test pair " + std::to_string(shown) + " after " +
                                std::to_string(summary.best_step) + " training steps",
                            matches_png);

  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("\ndemo finished in %.0f s. Files:\n", seconds);
  std::printf("  %-28s training and validation curves\n", summary.plot_path.c_str());
  std::printf("  %-28s matches of test pair %lld (green inlier, red outlier)\n",
              matches_png.c_str(), static_cast<long long>(shown));
  std::printf("  %-28s one row per training step\n", summary.log_path.c_str());
  if (!summary.compare_path.empty())
    std::printf("  %-28s the --compare-cpu differences\n", summary.compare_path.c_str());
  std::printf("  %-28s best checkpoint (HDF5, PyTorch state-dict names)\n",
              summary.best_checkpoint.c_str());
  std::printf("  %-28s evaluation reports\n", in_dir(out, "eval_*.json").c_str());
  std::printf("  %-28s the synthetic data sets\n", in_dir(out, "data/").c_str());
  return kExitOk;
}

}  // namespace oanet::cli
