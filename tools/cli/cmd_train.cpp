// oanet train --data TRAIN.h5 --val VAL.h5 --out DIR: trains OANet with the published defaults
// (core/config.py names for every model and loss option), on the Vulkan network or the CPU
// reference, optionally checking every K-th step against the CPU reference (--compare-cpu K).
#include <cstdio>
#include <string>
#include <vector>

#include "backends/backend_factory.h"
#include "host/train/trainer.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/mpi_ranks.h"
#include "tools/cli/shared_options.h"
#include "tools/cli/training_console.h"

namespace oanet::cli {
namespace {

// Given and not empty: --data "" is a usage error as much as no --data.
CLI::Option* required_path(CLI::Option* option) {
  return option->required()->check(
      [](const std::string& path) { return path.empty() ? "must not be empty" : std::string(); });
}

// What the strings of --data, --select and --lr_schedule become in TrainOptions.
struct TextOptions {
  std::vector<std::string> data;
  std::string select = selection_name(kDefaultSelection);
  std::string lr_schedule = lr_decay_name(LrDecay::kConstant);
  std::string reduction = parallel::reduction_name(parallel::Reduction::kOrdered);
};

// Every option binds to |options|, |device| or |text|: their initializers are the defaults.
void declare_options(CLI::App& app, TrainOptions& options, backends::DeviceChoice& device,
                     parallel::RankOptions& rank_options, TextOptions& text) {
  required_path(add_option(app, "data", text.data,
                           "training set in the OANet dump layout, PATH or PATH:WEIGHT; repeat "
                           "it to draw from several files in proportion to their weights"));
  required_path(add_option(app, "val", options.val_path, "validation set in the same layout"));
  required_path(add_option(app, "out", options.out_dir,
                           "output folder: checkpoints, training_log.csv, training_curves.png"));
  add_device_option(app, device);
  add_rank_options(app, rank_options, text.reduction);
  add_flag(app, "resume", options.resume,
           "continue the run in --out from checkpoint_last.h5, exactly");
  add_compare_options(app, options);
  add_option(app, "seed", options.seed, "initial weights, data order and crops");
  add_step_options(app, options);
  add_option(app, "val_intv", options.val_interval, "validate every this many steps");
  add_option(app, "max_skipped_in_a_row", options.max_skipped_in_a_row,
             "stop with exit code 3 after this many steps in a row skipped by the NaN guard");
  add_option(app, "save_intv", options.save_interval,
             "write checkpoint_last.h5 every this many steps");
  add_option(app, "val_pairs", options.val_max_pairs,
             "validate on the first this many pairs (0: all)");
  add_option(app, "select", text.select,
             "validation metric that picks checkpoint_best.h5, a tie going to the later step: "
             "map20_ransac | map5_ransac (after RANSAC on the network's inliers) | map20 (the "
             "published score, network alone) | f1")
      ->check(CLI::IsMember({"map20", "map20_ransac", "map5_ransac", "f1"}));
  add_option(app, "init", options.init_path,
             "start from this checkpoint's weights (e.g. an imported published model): fresh "
             "Adam state, step and data order; its model options must match",
             {"checkpoint"});
  add_option(app, "lr_schedule", text.lr_schedule,
             "constant (published) | cosine (to --lr_min at the last step) | step (× --lr_gamma "
             "every --lr_step_size steps)")
      ->check(CLI::IsMember({"constant", "cosine", "step"}));
  add_option(app, "lr_min", options.lr.min_lr, "cosine schedule: the rate at the last step");
  add_option(app, "lr_step_size", options.lr.step_size, "step schedule: steps between decays");
  add_option(app, "lr_gamma", options.lr.gamma, "step schedule: the factor of each decay");
  add_loss_options(app, options.loss);
  add_model_options(app, options.model);
  add_data_options(app, options.data);
  add_fundamental_option(app, options.data.use_fundamental);
}

// The command that continues this run: the same words, with --resume.
std::string resume_command(const Args& args, bool resuming) {
  std::string command = "oanet train";
  for (const std::string& word : args)
    command += word.find_first_of(" \t'\"") == std::string::npos ? " " + word
                                                                 : " '" + word + "'";
  return resuming ? command : command + " --resume";
}

}  // namespace

int cmd_train(const Args& args) {
  CLI::App app("Train OANet on a data set in the published dump layout, with the published "
               "defaults. Writes checkpoint_last.h5 (every save_intv steps; --resume continues "
               "from it exactly), checkpoint_best.h5 (best validation score of --select), "
               "training_log.csv and training_curves.png into --out.",
               "oanet train");
  configure_command(app);
  TrainOptions options;
  backends::DeviceChoice device;
  parallel::RankOptions rank_options;
  TextOptions text;
  declare_options(app, options, device, rank_options, text);
  if (!parse_command_line(app, args)) return kExitOk;
  apply_compare_default(app, device, options);
  check_options("oanet train", [&] {
    for (const std::string& spec : text.data) options.train_sets.push_back(parse_data_source(spec));
  });
  options.select = parse_selection(text.select);
  options.lr.decay = parse_lr_decay(text.lr_schedule);
  options.model.side_channels = options.data.side_channels();
  options.model.use_fundamental = options.data.use_fundamental;  // recorded in the checkpoints
  check_options("oanet train", [&] { options.validate(); });
  parallel::Communicator& ranks = ranks_for("oanet train", rank_options, text.reduction,
                                            options.batch_size, "--train_batch_size");
  device.auto_shape = {options.batch_size, backends::AutoShape{}.points, /*training=*/true};
  backends::BackendSelection selection =
      backends::make_backend_for_ranks(device, options.model, ranks);
  std::printf("training on %s\n", selection.note.c_str());
  std::unique_ptr<ModelBackend> reference;  // rank 0 compares the global step
  if (options.compare_every > 0 && ranks.root())
    reference = backends::make_cpu_backend(options.model);
  Trainer trainer(options, std::move(selection.backend), std::move(reference), &ranks);
  TrainingSummary summary;
  return run_training(trainer, summary, resume_command(args, options.resume), ranks.root());
}

}  // namespace oanet::cli
