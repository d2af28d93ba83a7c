// Issue #12, "Why" 5: what --resume reads from a checkpoint's metadata is checked. A negative or
// fractional count, a NaN, and a seed that is no number used to resume silently (NaN cast to an
// integer is undefined; "banana" read as seed 0).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "host/train/training_checkpoint.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

using test::expect_error_naming;

Checkpoint checkpoint_of_a_run() {
  TrainingState state;
  state.seed = 12345678901234567ull;
  state.sampler.sources = {{2, 5}};
  state.skipped = 1;
  state.best_score = 0.5;
  state.best_step = 10;
  state.batch_size = 4;
  Checkpoint c;
  put_training_state(state, c);
  return c;
}

TEST(UntrustedResume, TheStateOfARunReadsBack) {
  const TrainingState back = get_training_state(checkpoint_of_a_run(), "c.h5");
  EXPECT_EQ(back.seed, 12345678901234567ull);
  EXPECT_EQ(back.sampler.sources.at(0).position, 5);
  EXPECT_EQ(back.skipped, 1);
  EXPECT_EQ(back.best_step, 10);
}

TEST(UntrustedResume, CountsMustBeNonNegativeIntegers) {
  for (const char* key : {"skipped_steps", "sampler_epoch", "sampler_position", "train_batch_size"}) {
    for (double bad : {double(NAN), -5.0, 2.5, double(INFINITY), 1e300}) {
      Checkpoint c = checkpoint_of_a_run();
      c.metadata.numbers[key] = bad;
      expect_error_naming([&] { get_training_state(c, "c.h5"); }, {"c.h5", key});
    }
  }
}

TEST(UntrustedResume, BestStepMayBeMinusOneButNotLess) {
  Checkpoint c = checkpoint_of_a_run();
  c.metadata.numbers["best_step"] = -1;
  c.metadata.numbers["best_acc"] = -1;
  EXPECT_EQ(get_training_state(c, "c.h5").best_step, -1);
  c.metadata.numbers["best_step"] = -2;
  expect_error_naming([&] { get_training_state(c, "c.h5"); }, {"c.h5", "best_step"});
  c = checkpoint_of_a_run();
  c.metadata.numbers["best_acc"] = NAN;
  expect_error_naming([&] { get_training_state(c, "c.h5"); }, {"c.h5", "best_acc"});
}

TEST(UntrustedResume, TheSeedMustBeADecimalNumber) {
  for (const char* bad : {"banana", "", "12x", "-3", "99999999999999999999999"}) {
    Checkpoint c = checkpoint_of_a_run();
    c.metadata.text["train_seed"] = bad;
    expect_error_naming([&] { get_training_state(c, "c.h5"); }, {"c.h5", "train_seed"});
  }
}

}  // namespace
}  // namespace oanet
