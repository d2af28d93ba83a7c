#include "tools/cli/shared_options.h"

#include "host/core/json_text.h"
#include "tools/cli/args.h"

namespace oanet::cli {

// The limits of host/core/config.h; the memory a combination needs is checked once all are
// parsed (ModelConfig::validate through check_options).
void add_model_options(CLI::App& app, ModelConfig& model) {
  const std::string why = "the limit of host/core/config.h";
  add_option(app, "net_channels", model.net_channels, "channels C", {"channels"})
      ->check(integer_in(1, kMaxNetChannels, why));
  add_option(app, "clusters", model.clusters, "clusters K of the differentiable pooling")
      ->check(integer_in(1, kMaxClusters, why));
  add_option(app, "net_depth", model.net_depth, "blocks, split over the iter_num + 1 stages")
      ->check(integer_in(1, kMaxNetDepth, why + "; the published models use 12"));
  add_option(app, "iter_num", model.iter_num, "refinement stages after the first")
      ->check(integer_in(0, kMaxNetDepth - 1, "less than net_depth"));
}

void add_loss_options(CLI::App& app, LossConfig& loss) {
  add_option(app, "loss_essential_init_iter", loss.loss_essential_init_iter,
             "step from which the geometry loss is on");
  add_option(app, "loss_classif", loss.loss_classif, "weight of the classification loss")
      ->check(finite_number(0, false));
  add_option(app, "loss_essential", loss.loss_essential, "weight of the geometry loss")
      ->check(finite_number(0, false));
  add_option(app, "geo_loss_margin", loss.geo_loss_margin, "clamp of the per-point geometry loss")
      ->check(finite_number(0, true));
  add_inlier_threshold_option(app, loss);
}

void add_inlier_threshold_option(CLI::App& app, LossConfig& loss) {
  add_option(app, "obj_geod_th", loss.obj_geod_th,
             "inlier threshold on the ground-truth episym distance", {"geod-th"})
      ->check(finite_number(0, true));
}

void add_data_options(CLI::App& app, DataOptions& data) {
  add_option(app, "use_ratio", data.use_ratio, "0: ignore, 1: keep ratio < 0.8, 2: side channel");
  add_option(app, "use_mutual", data.use_mutual,
             "0: ignore, 1: keep mutual matches, 2: side channel");
}

void add_side_channel_options(CLI::App& app, int& use_ratio, int& use_mutual) {
  add_option(app, "use_ratio", use_ratio, "0: ignore, 1: keep ratio < 0.8, 2: side channel; -1: "
             "what the checkpoint was trained with (0 without a model)");
  add_option(app, "use_mutual", use_mutual, "0: ignore, 1: keep mutual matches, 2: side channel; "
             "-1: what the checkpoint was trained with (0 without a model)");
}

void add_fundamental_option(CLI::App& app, bool& use_fundamental) {
  add_flag(app, "use_fundamental", use_fundamental,
           "fundamental mode: points Hartley-normalised per image from pixels (K from the dump's "
           "f and c), the network estimates F; recorded in the checkpoint");
}

void add_step_options(CLI::App& app, TrainOptions& options) {
  add_option(app, "train_lr", options.adam.lr, "Adam learning rate", {"lr"})
      ->check(finite_number(0, true));
  add_option(app, "train_batch_size", options.batch_size, "pairs per step", {"batch"});
  add_option(app, "train_iter", options.iterations, "training steps", {"steps"});
}

void add_compare_options(CLI::App& app, TrainOptions& options) {
  add_option(app, "compare-cpu", options.compare_every,
             "every K steps also run the step on the CPU reference (0: off)");
  add_option(app, "compare-tol", options.compare_tolerance,
             "largest relative difference --compare-cpu accepts (" +
                 json_number(TrainOptions::kHalfCompareTolerance) + " with --precision half)");
}

void apply_compare_default(const CLI::App& app, const backends::DeviceChoice& device,
                           TrainOptions& options) {
  if (app.get_option("--compare-tol")->count() == 0 &&
      layers::parse_precision(device.precision) == layers::Precision::kHalf)
    options.compare_tolerance = TrainOptions::kHalfCompareTolerance;
}

void add_device_option(CLI::App& app, backends::DeviceChoice& device) {
  add_option(app, "device", device.name,
             "auto | vulkan | cpu (auto: Vulkan on a GPU or the OANET_DEVICE device; on a CPU "
             "Vulkan device whichever of it and the CPU network measures faster; else the CPU "
             "network)")
      ->check(CLI::IsMember(backends::kDeviceChoices));
  add_option(app, "precision", device.precision,
             "Vulkan: fast (default: plain float32) | exact (the forward rounded as the CPU "
             "reference's float path) | half (fast with the stored maps in float16, where the "
             "device supports it); CPU: fast (default: the fast CPU network) | float (the CPU "
             "reference; on Vulkan an error: use exact)")
      ->check(CLI::IsMember(layers::precision_choices()));
  add_option(app, "threads", device.threads,
             "CPU threads of the CPU networks, SIFT and RANSAC (0: every core)")
      ->check(CLI::Range(0, 1024));
}

void add_max_pixels_option(CLI::App& app, SiftOptions& sift) {
  add_option(app, "max-pixels", sift.max_pixels,
             "refuse an image of more pixels than this, from its header before decoding "
             "(PNG, JPEG)")
      ->check(at_least(1));
}

void add_rank_options(CLI::App& app, parallel::RankOptions& options, std::string& reduction) {
  add_option(app, "reduction", reduction,
             "how ranks add gradients: ordered (rank order in double, the same bits every run) "
             "| mpi (MPI_Allreduce, less traffic for many ranks)")
      ->check(CLI::IsMember({"ordered", "mpi"}));
  add_option(app, "rank-timeout", options.timeout_seconds,
             "seconds a rank waits in a collective before naming the ranks that did not come and "
             "stopping the job (exit 5); must outlast rank 0's validation")
      ->check(CLI::PositiveNumber);
}

}  // namespace oanet::cli
