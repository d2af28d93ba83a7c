// On the demo's data (oanet demo's generator, 96–128 correspondences, 10–95% outliers) and its
// model (C 32, K 16, depth 12, two stages, batch 8, lr 3e-3), a Vulkan training run in fast mode
// and one in exact mode from the same seed reach the same validation mAP@20 within 2 points, and
// both clearly beat the untrained model; so does a run in half mode (float16 maps), against the
// fast one, where the device supports it. The schedule is the demo's, shortened to fit lavapipe.
//
// The two runs do not follow the same trajectory: the modes round differently, and a sample whose
// stage-0 weights have fewer than 8 positives has an arbitrary E (docs/training.md), so from the
// first such step on the runs see different second-stage inputs. What must agree is the level the
// validation curve reaches, and one validation is a noisy reading of it: the score moves by up to
// 5 points between validations 10 steps apart within one run, so the test compares the means of
// four validations over each run's second half, on 200 pairs. Measured over four seeds on lavapipe
// (fast − exact): these means differed by −0.4 … +1.0 points (rms 0.7); single validations at the
// end by up to 4.2; means of seven validations on 100 pairs by up to 1.4. On the easy set
// (2026-12-25, lavapipe): untrained 1.50, fast 21.44, exact 20.78, half 20.19.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "host/data/dataset.h"
#include "host/data/synthetic_pairs.h"
#include "host/train/parameter_init.h"
#include "host/train/trainer.h"
#include "host/train/training_log.h"
#include "host/train/validation.h"
#include "layers/vulkan_backend.h"
#include "tests/support/vulkan_test_context.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

constexpr std::int64_t kSteps = 120;
constexpr std::int64_t kValInterval = 20;  // over the second half
constexpr std::int64_t kValPairs = 200;
constexpr double kTolerance = 0.02;      // 2 points of mAP@20, the bound
constexpr double kLearnedMargin = 0.05;  // "clearly beats the untrained model": 5 points

// As oanet demo synthesizes its sets (tools/cli/cmd_demo.cpp): N in [96, 128], the generator's
// easy set (10-95 % outliers, clean labels).
void write_demo_data(const std::string& path, std::int64_t pairs, std::uint64_t seed) {
  SynthOptions o = easy_synth_options();
  o.pairs = pairs;
  o.points = 128;
  o.min_points = 96;
  o.seed = seed;
  write_synthetic_dataset(o, path, {});
}

// The demo's run (cmd_demo.cpp demo_training), kSteps long, without --compare-cpu.
TrainOptions demo_run(const test::TempDir& dir) {
  TrainOptions o;
  o.train_sets = {{dir.file("train.h5")}};
  o.val_path = dir.file("val.h5");
  write_demo_data(o.train_sets[0].path, 400, o.seed * 3 + 1);
  write_demo_data(o.val_path, kValPairs, o.seed * 3 + 2);
  o.model.net_channels = 32;
  o.model.clusters = 16;
  o.batch_size = 8;
  o.adam.lr = 3e-3;
  o.loss.loss_essential_init_iter = static_cast<int>(kSteps / 4);
  return o;
}

// Trains |o| to |steps| (resuming when o.resume), validating every |val_interval| steps.
TrainingSummary train_to(TrainOptions o, std::int64_t steps, std::int64_t val_interval,
                         layers::Precision precision, rt::Context& context) {
  o.iterations = steps;
  o.val_interval = val_interval;
  o.save_interval = steps;
  layers::NetworkOptions network;
  network.precision = precision;
  Trainer trainer(o, std::make_unique<layers::VulkanBackend>(o.model, context, network), nullptr);
  return trainer.run();
}

// The validation scores (mAP@20 proxy) of a run, in step order.
std::vector<double> validation_scores(const TrainingSummary& summary, int stages) {
  std::vector<double> scores;
  for (const LogRow& row : read_training_log(summary.log_path, stages))
    if (row.validation) scores.push_back(row.validation->map20);
  return scores;
}

double mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

// A fresh run in |precision| mode; its validation scores, printed. The first half validates once,
// at its end, and the run resumes (exactly: Resume.StoppedAndResumedRunIsBitIdentical) to validate
// every kValInterval steps: validating the first half as often would cost as much again, for
// scores the test does not compare.
std::vector<double> train_in_mode(TrainOptions o, layers::Precision precision,
                                  const test::TempDir& dir, rt::Context& context) {
  const std::string mode = layers::precision_name(precision);
  o.out_dir = dir.file("run_" + mode);
  const TrainingSummary first = train_to(o, kSteps / 2, kSteps / 2, precision, context);
  o.resume = true;
  const TrainingSummary summary = train_to(o, kSteps, kValInterval, precision, context);
  EXPECT_EQ(summary.skipped, 0) << mode;
  const std::vector<double> scores = validation_scores(summary, o.model.stages());
  std::printf("[ mAP@20   ] %-5s after %lld, %lld, ... %lld steps:", mode.c_str(),
              static_cast<long long>(kSteps / 2), static_cast<long long>(kSteps / 2 + kValInterval),
              static_cast<long long>(kSteps));
  for (double s : scores) std::printf(" %5.2f", 100 * s);
  std::printf("  (best %.2f, %.0f s)\n", 100 * summary.best_score, first.seconds + summary.seconds);
  return scores;
}

TEST(PrecisionTraining, FastExactAndHalfRunsReachTheSameValidationMap) {
  std::string why;
  rt::Context* context = test::vulkan_context_if_any(why);
  if (!context) GTEST_SKIP() << "no Vulkan device: " << why;
  test::TempDir dir;
  const TrainOptions o = demo_run(dir);
  const Dataset val(o.val_path);

  layers::VulkanBackend untrained(o.model, *context);  // fast mode: half the CPU reference's time
  untrained.set_state(initial_model_state(o.model, o.seed));
  const double before = validate_model(untrained, val, o.loss.obj_geod_th, 0).map20;
  std::printf("[ mAP@20   ] untrained %.2f (%lld validation pairs)\n", 100 * before,
              static_cast<long long>(val.size()));

  const std::vector<double> fast = train_in_mode(o, layers::Precision::kFast, dir, *context);
  const std::vector<double> exact = train_in_mode(o, layers::Precision::kExact, dir, *context);
  const std::size_t validations = 1 + (kSteps / 2) / kValInterval;
  ASSERT_EQ(fast.size(), validations);
  ASSERT_EQ(exact.size(), validations);
  const double level_fast = mean(fast), level_exact = mean(exact);
  std::printf("[ mAP@20   ] mean: fast %.2f, exact %.2f, difference %.2f points\n",
              100 * level_fast, 100 * level_exact, 100 * std::abs(level_fast - level_exact));

  EXPECT_LE(std::abs(level_fast - level_exact), kTolerance);
  EXPECT_GT(level_fast, before + kLearnedMargin);
  EXPECT_GT(level_exact, before + kLearnedMargin);
  if (context->device().supports_float16()) {
    const std::vector<double> half = train_in_mode(o, layers::Precision::kHalf, dir, *context);
    ASSERT_EQ(half.size(), validations);
    const double level_half = mean(half);
    std::printf("[ mAP@20   ] mean: half %.2f, fast %.2f, difference %.2f points\n",
                100 * level_half, 100 * level_fast, 100 * std::abs(level_half - level_fast));
    EXPECT_LE(std::abs(level_half - level_fast), kTolerance);
    EXPECT_GT(level_half, before + kLearnedMargin);
  } else {
    std::printf("[ mAP@20   ] half: not run, %s lacks %s\n", context->device().name.c_str(),
                context->device().float16_missing().c_str());
  }
  test::expect_no_validation_messages(*context);
}

}  // namespace
}  // namespace oanet
