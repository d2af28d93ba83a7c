// oanet train --data TRAIN.h5 --val VAL.h5 --out DIR: trains OANet with the published defaults
// (core/config.py names for every model and loss option), on the Vulkan network or the CPU
// reference, optionally checking every K-th step against the CPU reference (--compare-cpu K).
#include <cstdio>
#include <string>

#include "host/train/trainer.h"
#include "tools/cli/args.h"
#include "tools/cli/backend_factory.h"
#include "tools/cli/commands.h"
#include "tools/cli/shared_options.h"
#include "tools/cli/training_console.h"

namespace oanet::cli {
namespace {

// Given and not empty: --data "" is a usage error as much as no --data.
CLI::Option* required_path(CLI::Option* option) {
  return option->required()->check(
      [](const std::string& path) { return path.empty() ? "must not be empty" : std::string(); });
}

// Every option binds to |options| or |device|: their initializers are the defaults.
void declare_options(CLI::App& app, TrainOptions& options, DeviceChoice& device) {
  required_path(
      add_option(app, "data", options.train_path, "training set in the OANet dump layout"));
  required_path(add_option(app, "val", options.val_path, "validation set in the same layout"));
  required_path(add_option(app, "out", options.out_dir,
                           "output folder: checkpoints, training_log.csv, training_curves.png"));
  add_device_option(app, device);
  add_flag(app, "resume", options.resume,
           "continue the run in --out from checkpoint_last.h5, exactly");
  add_compare_options(app, options);
  add_option(app, "seed", options.seed, "initial weights, data order and crops");
  add_step_options(app, options);
  add_option(app, "val_intv", options.val_interval, "validate every this many steps");
  add_option(app, "save_intv", options.save_interval,
             "write checkpoint_last.h5 every this many steps");
  add_option(app, "val_pairs", options.val_max_pairs,
             "validate on the first this many pairs (0: all)");
  add_loss_options(app, options.loss);
  add_model_options(app, options.model);
  add_data_options(app, options.data);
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
               "from it exactly), checkpoint_best.h5 (best validation mAP@20 without RANSAC), "
               "training_log.csv and training_curves.png into --out.",
               "oanet train");
  configure_command(app);
  TrainOptions options;
  DeviceChoice device;
  declare_options(app, options, device);
  if (!parse_command_line(app, args)) return kExitOk;
  options.model.side_channels = options.data.side_channels();
  check_options("oanet train", [&] { options.validate(); });
  BackendSelection selection = make_backend(device, options.model);
  std::printf("training on %s\n", selection.note.c_str());
  std::unique_ptr<ModelBackend> reference;
  if (options.compare_every > 0) reference = make_cpu_backend(options.model);
  Trainer trainer(options, std::move(selection.backend), std::move(reference));
  TrainingSummary summary;
  return run_training(trainer, summary, resume_command(args, options.resume));
}

}  // namespace oanet::cli
