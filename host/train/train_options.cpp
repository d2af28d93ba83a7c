#include "host/train/train_options.h"

#include <cmath>

#include "base/error.h"

namespace oanet {

void TrainOptions::validate() const {
  OANET_CHECK(!train_sets.empty(), "no training data: give --data");
  OANET_CHECK(train_sets.size() <= kMaxTrainFiles, train_sets.size(), " --data files; at most ",
              kMaxTrainFiles, " are supported");
  for (const DataSource& source : train_sets) {
    OANET_CHECK(!source.path.empty(), "a training data path (--data) is empty");
    OANET_CHECK(std::isfinite(source.weight) && source.weight > 0, "--data ", source.path,
                ": the weight must be positive, got ", source.weight);
  }
  OANET_CHECK(!val_path.empty(), "the validation data path (--val) is empty");
  OANET_CHECK(!out_dir.empty(), "the output folder (--out) is empty");
  model.validate();
  data.validate();
  OANET_CHECK(model.side_channels == data.side_channels(), "the model expects ",
              model.side_channels, " side channels but use_ratio ", data.use_ratio,
              " / use_mutual ", data.use_mutual, " give ", data.side_channels());
  OANET_CHECK(model.use_fundamental == data.use_fundamental, "the model is in ",
              model.use_fundamental ? "fundamental" : "essential", " mode but the data in ",
              data.use_fundamental ? "fundamental" : "essential", " mode");
  OANET_CHECK(init_path.empty() || !resume, "--init starts a new run and --resume "
              "continues one: give one of them");
  OANET_CHECK(batch_size >= 1, "train_batch_size must be at least 1, got ", batch_size);
  OANET_CHECK(iterations >= 1, "train_iter must be at least 1, got ", iterations);
  OANET_CHECK(val_interval >= 1, "val_intv must be at least 1, got ", val_interval);
  OANET_CHECK(max_skipped_in_a_row >= 1, "max_skipped_in_a_row must be at least 1, got ",
              max_skipped_in_a_row);
  OANET_CHECK(save_interval >= 1, "save_intv must be at least 1, got ", save_interval);
  OANET_CHECK(val_max_pairs >= 0, "val_max_pairs must be >= 0 (0 = all), got ", val_max_pairs);
  OANET_CHECK(compare_every >= 0, "--compare-cpu must be >= 0 (0 = off), got ", compare_every);
  OANET_CHECK(compare_tolerance > 0, "--compare-tol must be positive, got ", compare_tolerance);
  // Every weight finite: one Inf or NaN makes every step a skipped one, and the run "succeeds".
  OANET_CHECK(std::isfinite(adam.lr) && adam.lr > 0, "train_lr must be positive and finite, got ",
              adam.lr);
  OANET_CHECK(std::isfinite(loss.obj_geod_th) && loss.obj_geod_th > 0,
              "obj_geod_th must be positive and finite, got ", loss.obj_geod_th);
  OANET_CHECK(std::isfinite(loss.geo_loss_margin) && loss.geo_loss_margin > 0,
              "geo_loss_margin must be positive and finite, got ", loss.geo_loss_margin);
  OANET_CHECK(std::isfinite(loss.loss_classif) && loss.loss_classif >= 0,
              "loss_classif must be non-negative and finite, got ", loss.loss_classif);
  OANET_CHECK(std::isfinite(loss.loss_essential) && loss.loss_essential >= 0,
              "loss_essential must be non-negative and finite, got ", loss.loss_essential);
  lr.validate(adam.lr);
  OANET_CHECK(loss.loss_essential_init_iter >= 0, "loss_essential_init_iter must be >= 0, got ",
              loss.loss_essential_init_iter);
}

}  // namespace oanet
