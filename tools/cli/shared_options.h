// The options more than one command takes, each declared once, here, and bound to the struct it
// configures. Model, loss, data and step options carry the names of the published config.py
// (with '_'); the others are ours (with '-'). Both spellings work either way (tools/cli/args.h).
#pragma once
#include "backends/backend_factory.h"
#include "host/core/config.h"
#include "host/data/dataset.h"
#include "host/data/sift_matching.h"
#include "host/parallel/communicator.h"
#include "host/train/train_options.h"

namespace CLI {
class App;
}

namespace oanet::cli {

// --net_channels, --clusters, --net_depth, --iter_num (train, demo).
void add_model_options(CLI::App& app, ModelConfig& model);

// --loss_essential_init_iter, --loss_classif, --loss_essential, --geo_loss_margin and
// add_inlier_threshold_option's --obj_geod_th (train).
void add_loss_options(CLI::App& app, LossConfig& loss);

// --obj_geod_th, the ground-truth inlier threshold (train, eval; eval's --geod-th before 0.2.0).
void add_inlier_threshold_option(CLI::App& app, LossConfig& loss);

// --use_ratio, --use_mutual: what the data sets' ratio and mutual side information is used for
// (train).
void add_data_options(CLI::App& app, DataOptions& data);

// --use_ratio, --use_mutual of the commands that run a checkpoint (match, eval): as add_data_options,
// or kFromCheckpoint (-1, the default: what the checkpoint was trained with; host/match/
// match_filters.h).
void add_side_channel_options(CLI::App& app, int& use_ratio, int& use_mutual);

// --use_fundamental: the fundamental mode (points Hartley-normalised per image from pixels, the
// network's E a fundamental matrix; host/geometry/fundamental.h) (train, eval, match).
void add_fundamental_option(CLI::App& app, bool& use_fundamental);

// --train_lr, --train_batch_size, --train_iter: how long and in what steps a run trains (train,
// demo; the demo's --lr, --batch and --steps before 0.2.0).
void add_step_options(CLI::App& app, TrainOptions& options);

// --compare-cpu, --compare-tol: the check against the CPU reference while training (train, demo).
void add_compare_options(CLI::App& app, TrainOptions& options);
// After parsing: --compare-tol's default for |device|'s precision where the user gave none
// (TrainOptions::kHalfCompareTolerance in half mode).
void apply_compare_default(const CLI::App& app, const backends::DeviceChoice& device,
                           TrainOptions& options);

// --device auto|vulkan|cpu and --precision (layers::precision_choices()) of the commands that run
// the model (train, eval, demo).
void add_device_option(CLI::App& app, backends::DeviceChoice& device);

// --max-pixels of the commands that read images (match, dump): the limit checked from an image's
// header before it is decoded (host/data/image_file.h).
void add_max_pixels_option(CLI::App& app, SiftOptions& sift);

// --reduction ordered|mpi and --rank-timeout of the commands that run as ranks under mpirun
// (train, bench train-parallel; docs/parallel.md), into |options| and |reduction| (its name).
void add_rank_options(CLI::App& app, parallel::RankOptions& options, std::string& reduction);

}  // namespace oanet::cli
