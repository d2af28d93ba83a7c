// The options that make training on real data practical: --select (a tie goes to the later
// step), --init (weights from a checkpoint, config checked), the learning-rate schedules, and
// several --data files resuming exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "host/core/checkpoint.h"
#include "base/error.h"
#include "host/train/trainer.h"
#include "host/train/training_log.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

TEST(LrSchedule, ConstantCosineAndStep) {
  LrSchedule s;
  EXPECT_EQ(s.rate(1e-3, 500, 1000), 1e-3);
  s.decay = LrDecay::kCosine;
  s.min_lr = 1e-5;
  EXPECT_DOUBLE_EQ(s.rate(1e-3, 0, 101), 1e-3);
  EXPECT_DOUBLE_EQ(s.rate(1e-3, 50, 101), 1e-5 + 0.5 * (1e-3 - 1e-5));  // half way: the mean
  EXPECT_DOUBLE_EQ(s.rate(1e-3, 100, 101), 1e-5);                       // the last step
  s.decay = LrDecay::kStep;
  s.step_size = 10;
  s.gamma = 0.5;
  EXPECT_DOUBLE_EQ(s.rate(1e-3, 9, 100), 1e-3);
  EXPECT_DOUBLE_EQ(s.rate(1e-3, 10, 100), 5e-4);
  EXPECT_DOUBLE_EQ(s.rate(1e-3, 25, 100), 2.5e-4);
  s.step_size = 0;
  EXPECT_THROW(s.validate(1e-3), Error);
  s.step_size = 10;
  s.gamma = 1.5;
  EXPECT_THROW(s.validate(1e-3), Error);
  s.decay = LrDecay::kCosine;
  s.min_lr = 2e-3;  // above the base rate
  EXPECT_THROW(s.validate(1e-3), Error);
  EXPECT_THROW(parse_lr_decay("linear"), Error);
}

TEST(Selection, NamesAndScores) {
  for (const char* name : {"map20", "map20_ransac", "map5_ransac", "f1"})
    EXPECT_STREQ(selection_name(parse_selection(name)), name);
  EXPECT_THROW(parse_selection("map10"), Error);
  ValidationResult v;
  v.map20 = 0.1;
  v.f_score = 0.4;
  v.with_ransac = true;
  v.map20_ransac = 0.6;
  v.map5_ransac = 0.3;
  EXPECT_EQ(selection_score(v, Selection::kMap20), 0.1);
  EXPECT_EQ(selection_score(v, Selection::kF1), 0.4);
  EXPECT_EQ(selection_score(v, Selection::kMap20Ransac), 0.6);
  EXPECT_EQ(selection_score(v, Selection::kMap5Ransac), 0.3);
  v.with_ransac = false;
  EXPECT_THROW(selection_score(v, Selection::kMap20Ransac), Error);
  EXPECT_TRUE(improves(0.5, 0.5));  // a tie goes to the later step
  EXPECT_FALSE(improves(0.4, 0.5));
}

// The step whose validation score is the last maximum of the log.
std::int64_t last_best_step(const std::vector<LogRow>& rows, Selection select) {
  double best = -1;
  std::int64_t step = -1;
  for (const LogRow& row : rows) {
    if (!row.validation) continue;
    const double score = selection_score(*row.validation, select);
    if (score >= best) {
      best = score;
      step = row.step + 1;  // steps trained when it validated
    }
  }
  return step;
}

TEST(Selection, BestCheckpointIsTheLastMaximumOfTheChosenMetric) {
  test::TempDir dir;
  for (Selection select : {Selection::kMap20Ransac, Selection::kF1}) {
    TrainOptions o = test::small_run(dir, 24, 64);
    o.out_dir = dir.file(std::string("run_") + selection_name(select));
    o.select = select;
    o.iterations = 8;
    o.val_interval = 1;
    const TrainingSummary summary = Trainer(o, test::cpu_backend(o), nullptr).run();
    const std::vector<LogRow> rows = read_training_log(summary.log_path, 2);
    EXPECT_EQ(summary.best_step, last_best_step(rows, select)) << selection_name(select);
    const Checkpoint best = load_checkpoint(summary.best_checkpoint);
    EXPECT_EQ(best.global_step, summary.best_step);
    for (const LogRow& row : rows)
      if (row.validation) {
        EXPECT_EQ(row.validation->with_ransac, needs_ransac(select));
      }
  }
}

TEST(Init, StartsFromTheCheckpointWithFreshAdamAndChecksTheConfig) {
  test::TempDir dir;
  TrainOptions first = test::small_run(dir, 24, 64);
  first.iterations = 3;
  Trainer(first, test::cpu_backend(first), nullptr).run();
  const Checkpoint start = load_checkpoint(last_checkpoint_path(first.out_dir));

  TrainOptions second = first;
  second.out_dir = dir.file("from_init");
  second.init_path = last_checkpoint_path(first.out_dir);
  second.iterations = 1;
  second.seed = 5;  // a new data order, as after --init on new data
  Trainer(second, test::cpu_backend(second), nullptr).run();
  const Checkpoint after = load_checkpoint(last_checkpoint_path(second.out_dir));
  EXPECT_EQ(after.global_step, 1);
  EXPECT_EQ(after.adam.step, 1);  // a fresh optimizer
  // One Adam step moves every weight by at most about lr from where the checkpoint left it.
  double moved = 0;
  for (std::size_t i = 0; i < start.state.parameters.size(); ++i)
    moved =
        std::max(moved, double(std::abs(after.state.parameters[i] - start.state.parameters[i])));
  EXPECT_GT(moved, 0.0);
  EXPECT_LE(moved, 1.01 * first.adam.lr);

  TrainOptions other = second;
  other.out_dir = dir.file("mismatch");
  other.model.net_channels = 32;
  try {
    Trainer(other, test::cpu_backend(other), nullptr).run();
    ADD_FAILURE() << "--init accepted a checkpoint of another model";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--init: net_channels is 32"), std::string::npos)
        << e.what();
  }
}

TEST(DataMixture, TwoFilesTrainAndResumeBitIdentically) {
  test::TempDir dir;
  TrainOptions full = test::small_run(dir, 20, 64);
  test::write_synthetic(dir.file("second.h5"), 9, 80, 21);
  full.train_sets = {{full.train_sets[0].path, 2.0}, {dir.file("second.h5"), 1.0}};
  full.iterations = 6;
  full.save_interval = 3;
  full.out_dir = dir.file("full");
  Trainer(full, test::cpu_backend(full), nullptr).run();

  TrainOptions stopped = full;
  stopped.out_dir = dir.file("stopped");
  stopped.iterations = 3;
  Trainer(stopped, test::cpu_backend(stopped), nullptr).run();
  TrainOptions resumed = full;
  resumed.out_dir = stopped.out_dir;
  resumed.resume = true;
  Trainer(resumed, test::cpu_backend(resumed), nullptr).run();

  const Checkpoint a = load_checkpoint(last_checkpoint_path(full.out_dir));
  const Checkpoint b = load_checkpoint(last_checkpoint_path(resumed.out_dir));
  EXPECT_EQ(a.state.parameters, b.state.parameters);
  EXPECT_EQ(a.adam.m, b.adam.m);

  TrainOptions reweighted = resumed;  // other weights: another data order
  reweighted.train_sets[1].weight = 3.0;
  EXPECT_THROW(Trainer(reweighted, test::cpu_backend(reweighted), nullptr).run(), Error);
}

}  // namespace
}  // namespace oanet
