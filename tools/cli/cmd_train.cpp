// oanet train --data TRAIN.h5 --val VAL.h5 --out DIR: trains OANet with the published defaults
// (core/config.py names for every model and loss option), on the Vulkan network or the CPU
// reference, optionally checking every K-th step against the CPU reference (--compare-cpu K).
#include <cstdio>
#include <string>

#include "host/train/trainer.h"
#include "tools/cli/args.h"
#include "tools/cli/backend_factory.h"
#include "tools/cli/commands.h"
#include "tools/cli/training_console.h"

namespace oanet::cli {
namespace {

void declare_options(ArgParser& p) {
  p.option("data", "", "training set in the OANet dump layout (required)")
      .option("val", "", "validation set in the same layout (required)")
      .option("out", "", "output folder: checkpoints, training_log.csv, training_curves.png")
      .option("device", "auto", "auto | vulkan | cpu")
      .flag("resume", "continue the run in --out from checkpoint_last.h5, exactly")
      .option("compare-cpu", "0", "every K steps also run the step on the CPU reference (0: off)")
      .option("compare-tol", "0.1", "largest relative difference --compare-cpu accepts")
      .option("seed", "0", "initial weights, data order and crops")
      .option("train_lr", "1e-3", "Adam learning rate")
      .option("train_batch_size", "32", "pairs per step")
      .option("train_iter", "500000", "training steps")
      .option("val_intv", "10000", "validate every this many steps")
      .option("save_intv", "1000", "write checkpoint_last.h5 every this many steps")
      .option("val_pairs", "0", "validate on the first this many pairs (0: all)")
      .option("loss_essential_init_iter", "20000", "step from which the geometry loss is on")
      .option("loss_classif", "1.0", "weight of the classification loss")
      .option("loss_essential", "0.5", "weight of the geometry loss")
      .option("geo_loss_margin", "0.1", "clamp of the per-point geometry loss")
      .option("obj_geod_th", "1e-4", "inlier threshold on the ground-truth episym distance")
      .option("net_channels", "128", "channels C")
      .option("clusters", "500", "clusters K of the differentiable pooling")
      .option("net_depth", "12", "blocks, split over the iter_num + 1 stages")
      .option("iter_num", "1", "refinement stages after the first")
      .option("use_ratio", "0", "0: ignore, 1: keep ratio < 0.8, 2: side channel")
      .option("use_mutual", "0", "0: ignore, 1: keep mutual matches, 2: side channel");
}

TrainOptions read_options(const ArgParser& p) {
  TrainOptions o;
  o.train_path = p.get("data");
  o.val_path = p.get("val");
  o.out_dir = p.get("out");
  if (o.train_path.empty() || o.val_path.empty() || o.out_dir.empty())
    throw UsageError("oanet train: --data, --val and --out are required (see --help)");
  o.resume = p.get_flag("resume");
  o.compare_every = p.get_int64("compare-cpu");
  o.compare_tolerance = p.get_double("compare-tol");
  o.seed = static_cast<std::uint64_t>(p.get_int64("seed"));
  o.adam.lr = p.get_double("train_lr");
  o.batch_size = p.get_int64("train_batch_size");
  o.iterations = p.get_int64("train_iter");
  o.val_interval = p.get_int64("val_intv");
  o.save_interval = p.get_int64("save_intv");
  o.val_max_pairs = p.get_int64("val_pairs");
  o.loss.loss_essential_init_iter = p.get_int("loss_essential_init_iter");
  o.loss.loss_classif = p.get_double("loss_classif");
  o.loss.loss_essential = p.get_double("loss_essential");
  o.loss.geo_loss_margin = p.get_double("geo_loss_margin");
  o.loss.obj_geod_th = p.get_double("obj_geod_th");
  o.model.net_channels = p.get_int("net_channels");
  o.model.clusters = p.get_int("clusters");
  o.model.net_depth = p.get_int("net_depth");
  o.model.iter_num = p.get_int("iter_num");
  o.data.use_ratio = p.get_int("use_ratio");
  o.data.use_mutual = p.get_int("use_mutual");
  o.model.side_channels = o.data.side_channels();
  return o;
}

}  // namespace

int cmd_train(const Args& args) {
  ArgParser p("train",
              "Train OANet on a data set in the published dump layout, with the published "
              "defaults. Writes checkpoint_last.h5 (every save_intv steps; --resume continues "
              "from it exactly), checkpoint_best.h5 (best validation mAP@20 without RANSAC), "
              "training_log.csv and training_curves.png into --out.");
  declare_options(p);
  if (!p.parse(args)) return kExitOk;
  const TrainOptions options = read_options(p);
  options.validate();
  BackendSelection selection = make_backend(p.get("device"), options.model);
  std::printf("training on %s\n", selection.note.c_str());
  std::unique_ptr<ModelBackend> reference;
  if (options.compare_every > 0) reference = make_cpu_backend(options.model);
  Trainer trainer(options, std::move(selection.backend), std::move(reference));
  TrainingSummary summary;
  return run_training(trainer, summary);
}

}  // namespace oanet::cli
