// A short training run on synthetic data learns: the loss falls and the validation score (the
// published mAP@20 proxy) beats the untrained model's; the run writes its CSV log and PNG curves.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/train/parameter_init.h"
#include "host/train/trainer.h"
#include "host/train/training_log.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

double mean_loss(const std::vector<LogRow>& rows, std::size_t begin, std::size_t end) {
  double sum = 0;
  for (std::size_t i = begin; i < end; ++i) sum += rows[i].loss;
  return sum / static_cast<double>(end - begin);
}

TEST(TrainingRun, LossFallsAndValidationBeatsUntrained) {
  test::TempDir dir;
  TrainOptions o = test::small_run(dir, 64, 96);
  o.iterations = 80;
  o.val_interval = 20;
  o.save_interval = 80;
  o.batch_size = 8;
  o.adam.lr = 5e-3;  // a few dozen steps must show learning
  o.loss.loss_essential_init_iter = 20;

  reference::CpuBackend untrained(o.model);
  untrained.set_state(initial_model_state(o.model, o.seed));
  const ValidationResult before =
      validate_model(untrained, Dataset(o.val_path), o.loss.obj_geod_th, 0);

  Trainer trainer(o, test::cpu_backend(o), nullptr);
  const TrainingSummary summary = trainer.run();
  const std::vector<LogRow> rows = read_training_log(summary.log_path, o.model.stages());
  ASSERT_EQ(rows.size(), 80u);
  EXPECT_EQ(summary.skipped, 0);

  // Each step sees other pairs and crops, so compare means over 10 steps: the classification
  // loss of a 2-stage model starts near 2·ln 2 and must have dropped by a clear margin.
  const double first = mean_loss(rows, 0, 10), last = mean_loss(rows, 70, 80);
  EXPECT_LT(last, 0.8 * first) << "first 10 steps " << first << ", last 10 steps " << last;

  // The score of the best checkpoint (best of four validations) against the untrained model,
  // which almost never gets a pose within 20° without RANSAC; the inlier F-score must improve
  // too (untrained: few logits are positive).
  EXPECT_GT(summary.best_score, before.map20 + 0.04)
      << "untrained mAP@20 " << before.map20 << ", best trained " << summary.best_score;
  ASSERT_TRUE(rows.back().validation);
  EXPECT_GT(rows.back().validation->f_score, before.f_score + 0.2);
}

TEST(TrainingRun, WritesCsvLogAndPngCurves) {
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir);
  Trainer trainer(o, test::cpu_backend(o), nullptr);
  const TrainingSummary summary = trainer.run();

  const std::vector<LogRow> rows = read_training_log(summary.log_path, o.model.stages());
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(o.iterations));
  int validations = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].step, static_cast<std::int64_t>(i));
    EXPECT_TRUE(std::isfinite(rows[i].loss));
    EXPECT_GT(rows[i].pairs_per_s, 0);
    ASSERT_EQ(rows[i].stages.size(), 2u);
    // The geometry term is logged as 0 before loss_essential_init_iter and is on after it.
    if (rows[i].step < o.loss.loss_essential_init_iter) {
      EXPECT_EQ(rows[i].stages[0].geo, 0);
    }
    validations += rows[i].validation.has_value();
  }
  EXPECT_GT(rows.back().stages[0].geo, 0);
  EXPECT_EQ(validations, 2);  // after steps 3 and 6 (val_interval 3)

  const cv::Mat png = cv::imread(summary.plot_path, cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty()) << summary.plot_path;
  EXPECT_EQ(png.cols, 1280);
  EXPECT_EQ(png.rows, 440);
  // Not blank: the curves, axes and text put many non-white pixels on the canvas.
  cv::Mat gray;
  cv::cvtColor(png, gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(gray < 200), 2000);
}

}  // namespace
}  // namespace oanet
