// host/train/skipped_steps.h: a run whose steps the NaN guard keeps skipping stops (50 in a row,
// or every one of the first 20), naming the cause and the pairs; a run that skips some reports
// the rate and the pairs most often in skipped batches.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "host/train/skipped_steps.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

StepReport step(bool skipped, double loss = 1.0) {
  StepReport r;
  r.skipped = skipped;
  r.loss_total = loss;
  return r;
}

const std::vector<MixtureIndex> kBadBatch = {{0, 3}, {1, 7}};
const std::vector<MixtureIndex> kGoodBatch = {{0, 1}, {0, 2}};

TEST(SkippedSteps, FiftyInARowStopTheRunNamingThePairs) {
  SkippedSteps steps({"a.h5", "b.h5"}, kMaxSkippedInARow);
  steps.record(0, step(false), kGoodBatch, 1000);
  for (std::int64_t s = 1; s < kMaxSkippedInARow; ++s)
    steps.record(s, step(true), kBadBatch, 1000 - s);
  try {
    steps.record(kMaxSkippedInARow, step(true), kBadBatch, 900);
    FAIL() << "the 50th skipped step in a row did not stop the run";
  } catch (const TrainingStalled& e) {
    const std::string what = e.what();
    for (const char* part :
         {"training cannot learn", "50 steps in a row", "steps 1..50", "gradient was not finite",
          "a.h5 pair 3 (50 steps)", "b.h5 pair 7 (50 steps)", "--train_lr"})
      EXPECT_NE(what.find(part), std::string::npos) << part << " not in: " << what;
  }
}

TEST(SkippedSteps, EveryOneOfTheFirstTwentyStopsTheRun) {
  SkippedSteps steps({"a.h5"}, kMaxSkippedInARow);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::int64_t s = 0; s + 1 < kSkippedAtTheStart; ++s)
    steps.record(s, step(true, nan), {{0, s}}, 1000);
  test::expect_error_naming(
      [&] {
        steps.record(kSkippedAtTheStart - 1, step(true, nan), {{0, 99}}, 1000);
      },
      {"20 steps in a row", "every step of the run", "the loss was not finite", "a.h5 pair"});
}

TEST(SkippedSteps, AShortRunSkippedWholeStops) {
  SkippedSteps steps({"a.h5"}, kMaxSkippedInARow);
  steps.record(0, step(true), kBadBatch, 2);
  steps.record(1, step(true), kBadBatch, 1);
  EXPECT_THROW(steps.record(2, step(true), kBadBatch, 0), TrainingStalled);
}

TEST(SkippedSteps, SkipsThatDoNotLastAreReportedWithTheirPairs) {
  SkippedSteps steps({"a.h5", "b.h5"}, 3);
  for (std::int64_t s = 0; s < 100; ++s)
    steps.record(s, step(s % 2 == 1), s % 2 == 1 ? kBadBatch : kGoodBatch, 100 - s - 1);
  const std::string summary = steps.summary();
  EXPECT_NE(summary.find("skipped 50 of 100 steps (50%)"), std::string::npos) << summary;
  EXPECT_NE(summary.find("a.h5 pair 3 (50 steps)"), std::string::npos) << summary;
  EXPECT_EQ(SkippedSteps({"a.h5"}, 3).summary(), "");
}

TEST(SkippedSteps, TheLimitIsAnOption) {
  SkippedSteps steps({"a.h5"}, 2);
  steps.record(0, step(false), kGoodBatch, 10);
  steps.record(1, step(true), kBadBatch, 9);
  EXPECT_THROW(steps.record(2, step(true), kBadBatch, 8), TrainingStalled);
}

}  // namespace
}  // namespace oanet
