// --resume continues exactly: a run stopped after k steps and resumed ends with the same bits
// (weights, BatchNorm statistics, Adam moments, sampler position, log) as an uninterrupted run.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "host/core/checkpoint.h"
#include "host/train/trainer.h"
#include "host/train/training_checkpoint.h"
#include "host/train/training_log.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

TrainOptions resume_run(const test::TempDir& dir) {
  TrainOptions o = test::small_run(dir);
  o.iterations = 9;
  o.save_interval = 4;
  o.val_interval = 2;
  o.batch_size = 7;  // 48 pairs: step 6 gets the short batch of 6, step 7 a new epoch's shuffle
  return o;
}

TEST(Resume, StoppedAndResumedRunIsBitIdentical) {
  test::TempDir dir;
  TrainOptions full = resume_run(dir);
  full.out_dir = dir.file("full");
  Trainer(full, test::cpu_backend(full), nullptr).run();

  // The same run stopped after 6 steps (it saves after 4 and at its end, 6).
  TrainOptions stopped = full;
  stopped.out_dir = dir.file("stopped");
  stopped.iterations = 6;
  Trainer(stopped, test::cpu_backend(stopped), nullptr).run();
  // Roll its checkpoint back to step 4, as a kill between the two saves would have left it: the
  // log already has rows 4 and 5, which the resumed run must drop and recompute.
  TrainOptions to_four = stopped;
  to_four.out_dir = dir.file("four");
  to_four.iterations = 4;
  Trainer(to_four, test::cpu_backend(to_four), nullptr).run();
  std::filesystem::copy_file(last_checkpoint_path(to_four.out_dir),
                             last_checkpoint_path(stopped.out_dir),
                             std::filesystem::copy_options::overwrite_existing);

  TrainOptions resumed = full;
  resumed.out_dir = stopped.out_dir;
  resumed.resume = true;
  Trainer second(resumed, test::cpu_backend(resumed), nullptr);
  const TrainingSummary summary = second.run();
  EXPECT_EQ(summary.first_step, 4);
  EXPECT_EQ(summary.steps_run, 5);

  const Checkpoint a = load_checkpoint(last_checkpoint_path(full.out_dir));
  const Checkpoint b = load_checkpoint(last_checkpoint_path(resumed.out_dir));
  EXPECT_EQ(a.global_step, 9);
  EXPECT_EQ(b.global_step, 9);
  // Bit-identical, not merely close: the same float operations in the same order.
  EXPECT_EQ(a.state.parameters, b.state.parameters);
  EXPECT_EQ(a.state.buffers, b.state.buffers);
  EXPECT_EQ(a.state.num_batches_tracked, b.state.num_batches_tracked);
  EXPECT_EQ(a.adam.m, b.adam.m);
  EXPECT_EQ(a.adam.v, b.adam.v);
  EXPECT_EQ(a.adam.step, b.adam.step);
  const TrainingState sa = get_training_state(a, "full"), sb = get_training_state(b, "resumed");
  EXPECT_EQ(sa.sampler.sources[0].epoch, sb.sampler.sources[0].epoch);
  EXPECT_EQ(sa.sampler.sources[0].position, sb.sampler.sources[0].position);
  EXPECT_EQ(sa.sampler.sources[0].epoch, 1);  // the second epoch was reached
  EXPECT_EQ(sa.best_score, sb.best_score);
  EXPECT_EQ(sa.best_step, sb.best_step);

  // The log of the resumed run is the uninterrupted run's, row for row.
  const auto rows_a =
      read_training_log((std::filesystem::path(full.out_dir) / "training_log.csv").string(), 2);
  const auto rows_b = read_training_log(summary.log_path, 2);
  ASSERT_EQ(rows_a.size(), 9u);
  ASSERT_EQ(rows_b.size(), 9u);
  for (std::size_t i = 0; i < rows_a.size(); ++i) {
    EXPECT_EQ(rows_a[i].step, rows_b[i].step);
    EXPECT_EQ(rows_a[i].loss, rows_b[i].loss) << "step " << i;
    EXPECT_EQ(rows_a[i].validation.has_value(), rows_b[i].validation.has_value());
  }
}

TEST(Resume, RejectsADifferentSeedOrModel) {
  test::TempDir dir;
  TrainOptions o = test::small_run(dir);
  o.iterations = 2;
  Trainer(o, test::cpu_backend(o), nullptr).run();

  TrainOptions other_seed = o;
  other_seed.resume = true;
  other_seed.iterations = 4;
  other_seed.seed = 5;
  Trainer a(other_seed, test::cpu_backend(other_seed), nullptr);
  EXPECT_THROW(
      {
        try {
          a.run();
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("seed"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);

  TrainOptions other_model = o;
  other_model.resume = true;
  other_model.iterations = 4;
  other_model.model.net_channels = 8;
  Trainer b(other_model, test::cpu_backend(other_model), nullptr);
  EXPECT_THROW(b.run(), Error);
}

TEST(Resume, WithoutACheckpointSaysHowToStart) {
  test::TempDir dir;
  TrainOptions o = test::small_run(dir);
  o.resume = true;
  Trainer trainer(o, test::cpu_backend(o), nullptr);
  try {
    trainer.run();
    ADD_FAILURE() << "expected oanet::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint_last.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("without --resume"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace oanet
