// Everything `oanet train` is configured by: the model, the losses, Adam, the data options and the
// schedule, with the published defaults (core/config.py; oanet-implementation.md §3.6).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/core/config.h"
#include "host/core/model_api.h"
#include "host/data/data_mixture.h"
#include "host/data/dataset.h"
#include "host/train/lr_schedule.h"
#include "host/train/model_selection.h"
#include "host/train/skipped_steps.h"

namespace oanet {

struct TrainOptions {
  // Dump layout (oanet synth / oanet dump / the published dumps); several files are drawn from
  // by weight (data_mixture.h).
  std::vector<DataSource> train_sets;
  std::string val_path;
  // --init: start from this checkpoint's weights and BatchNorm statistics instead of the seed's
  // initialisation (fine-tuning, e.g. an imported published model); Adam, the step and the data
  // order start fresh. Empty: none. Not with resume.
  std::string init_path;
  std::string out_dir;     // checkpoints, training_log.csv, training_curves.png

  ModelConfig model;
  LossConfig loss;
  AdamConfig adam;  // train_lr → adam.lr, the base rate of |lr|
  LrSchedule lr;
  DataOptions data;
  Selection select = kDefaultSelection;  // the validation metric that picks checkpoint_best.h5

  std::int64_t batch_size = 32;        // train_batch_size
  std::int64_t iterations = 500000;    // train_iter: steps 0 … iterations−1
  std::int64_t val_interval = 10000;   // val_intv: validate after every this many steps
  std::int64_t save_interval = 1000;   // save_intv: last checkpoint after every this many steps
  std::int64_t val_max_pairs = 0;      // validate on the first this many pairs (0 = all)
  std::uint64_t seed = 0;              // initial weights, data order and crops
  // Skipped steps in a row that stop the run (host/train/skipped_steps.h).
  std::int64_t max_skipped_in_a_row = kMaxSkippedInARow;

  std::int64_t compare_every = 0;      // --compare-cpu K (0 = off)
  double compare_tolerance = 0.1;      // --compare-tol; see docs/training.md for why
  // --compare-tol's default in Vulkan half mode, whose float16 maps put the median gradient ~3×
  // below it (docs/training.md).
  static constexpr double kHalfCompareTolerance = 0.3;
  bool resume = false;                 // continue from <out_dir>/checkpoint_last.h5
  // Throws oanet::Error naming the option that is out of range.
  void validate() const;
};

}  // namespace oanet
