// Issue #12, "Why" 4 and 5: options out of range are usage errors (exit 2) that give the reason,
// before any memory is spent: --net_depth 2147483647 grew memory without bound, --iter_num
// 2147483647 overflowed (UBSan, config.h), --net_channels 20000 ended in bad_alloc, and
// --train_lr inf or --loss_classif nan trained a run of skipped steps that exited 0.
#include <gtest/gtest.h>

#include <string>

#include "tests/support/cli_run.h"
#include "tests/support/hdf5_craft.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

using CliRun = test::CliResult;

// `oanet train` on a tiny data set with |extra| options.
class TrainOptionRanges : public ::testing::Test {
 protected:
  void SetUp() override { test::write_synthetic(dir_.file("s.h5"), 4, 32, 1); }
  CliRun train(const std::string& extra) const {
    return test::run_cli("train --device cpu --data " + dir_.file("s.h5") + " --val " +
                         dir_.file("s.h5") + " --out " + dir_.file("run") +
                         " --train_iter 1 --val_pairs 1 --net_channels 8 --clusters 4"
                         " --net_depth 4 --train_batch_size 2 " +
                         extra);
  }
  void expect_usage_error(const std::string& extra, const std::string& reason) const {
    const CliRun r = train(extra);
    EXPECT_EQ(r.exit_code, 2) << extra << ": " << r.output;
    EXPECT_NE(r.output.find(reason), std::string::npos) << extra << ": " << r.output;
  }
  test::TempDir dir_;
};

TEST_F(TrainOptionRanges, ModelSizesBeyondTheirLimitsAreUsageErrors) {
  expect_usage_error("--net_depth 2147483647", "net_depth");
  expect_usage_error("--iter_num 2147483647", "iter_num");
  expect_usage_error("--net_channels 20000", "memory");
  expect_usage_error("--clusters 2000000000", "clusters");
  expect_usage_error("--net_channels 0", "net_channels");
  expect_usage_error("--net_depth 12 --iter_num 6", "net_depth");
}

TEST_F(TrainOptionRanges, RatesAndWeightsMustBeFiniteAndNonNegative) {
  expect_usage_error("--train_lr inf", "finite");
  expect_usage_error("--train_lr nan", "finite");
  expect_usage_error("--train_lr 0", "positive");
  expect_usage_error("--loss_classif nan", "finite");
  expect_usage_error("--loss_essential -1", "non-negative");
  expect_usage_error("--loss_essential inf", "finite");
  expect_usage_error("--geo_loss_margin nan", "finite");
  expect_usage_error("--obj_geod_th 0", "positive");
  expect_usage_error("--obj_geod_th -1e-4", "positive");
  expect_usage_error("--obj_geod_th nan", "finite");
}

// Issue #30: a batch larger than the data was silently clamped to it (2147483647 became 16).
TEST_F(TrainOptionRanges, ABatchLargerThanTheDataIsRefusedNotClamped) {
  const CliRun r = train("--train_batch_size 2147483647");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--train_batch_size 2147483647 is more than the 4 pairs"),
            std::string::npos)
      << r.output;
}

// Issue #30: values in range that still cannot train exited 0 after a run of skipped steps; they
// stop with exit code 3, naming the cause and the pairs (host/train/skipped_steps.h).
void expect_cannot_learn(const CliRun& r, const std::string& cause) {
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const std::string& part :
       {std::string("training cannot learn"), cause, std::string("s.h5 pair")})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << " not in:\n" << r.output;
}

TEST_F(TrainOptionRanges, AWeightThatOverflowsTheLossStopsTheRun) {
  expect_cannot_learn(train("--train_iter 30 --loss_classif 1e300"), "every step of the run");
}

// The first update makes every weight infinite; each later step is skipped.
TEST_F(TrainOptionRanges, ARateThatOverflowsTheWeightsStopsTheRun) {
  expect_cannot_learn(train("--train_iter 100 --train_lr 1e300"), "50 steps in a row");
  expect_cannot_learn(train("--train_iter 100 --train_lr 1e300 --max_skipped_in_a_row 3"),
                      "3 steps in a row");
  expect_usage_error("--max_skipped_in_a_row 0", "max_skipped_in_a_row");
}

TEST_F(TrainOptionRanges, CoordinatesThatOverflowStopTheRunNamingThePairs) {
  for (int pair = 0; pair < 4; ++pair)
    test::set_dataset_element(dir_.file("s.h5"), "/xs/" + std::to_string(pair), 0, 1e30);
  expect_cannot_learn(train("--train_iter 30"), "steps in a row");
}

TEST_F(TrainOptionRanges, ASmallValidRunStillTrains) {
  const CliRun r = train("--net_channels 8 --clusters 4 --net_depth 4 --train_batch_size 2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace
}  // namespace oanet
