// Data-parallel training over MPI (docs/parallel.md): `mpirun -np 2 oanet train` on lavapipe
// against one rank on the same global batch, resume across rank counts, a hung and a killed rank.
// Skipped where the build has no MPI or mpirun is missing (tools/setup_debian.sh installs it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/core/checkpoint.h"
#include "host/data/synthetic_pairs.h"
#include "tests/support/cli_run.h"

namespace oanet {
namespace {

namespace fs = std::filesystem;
using test::CliResult;

// Relative agreement of training on one rank and on two (the same float32 sums in another order).
// Far inside what each mode promises against float64 (docs/numerics.md: gradients within 1e-2 in
// the fast mode), and tight enough that a statistic or gradient of one shard instead of the global
// batch fails them by orders of magnitude.
constexpr double kLossTolerance = 1e-5;
struct Tolerances {
  double gradients, statistics;
};
Tolerances tolerances(const std::string& precision) {
  if (precision == "exact") return {1e-4, 1e-5};
  return {1e-3, 1e-4};  // fast: plain float32 sums, about 10× the exact mode's rounding
}

class DataParallel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Per process: ctest runs each test in its own process, several at once.
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("oanet_data_parallel_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    SynthOptions o;
    o.pairs = 8;
    o.points = 300;
    o.min_points = 300;
    o.seed = 11;
    write_synthetic_dataset(o, (*dir_ / "train.h5").string(), {});
    o.pairs = 2;
    o.seed = 12;
    write_synthetic_dataset(o, (*dir_ / "val.h5").string(), {});
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }

  void SetUp() override {
#ifndef OANET_MPIEXEC
    GTEST_SKIP() << "this build has no MPI (configure with -DOANET_MPI=ON, Debian libopenmpi-dev)";
#endif
  }

 public:
  // `oanet train` on the small model, |ranks| 0: without mpirun.
  static CliResult train(int ranks, const std::string& out, const std::string& extra,
                         const std::string& environment = "") {
    const fs::path d = *dir_;
    std::string command = environment + " ";
#ifdef OANET_MPIEXEC
    if (ranks > 0)
      command += std::string(OANET_MPIEXEC) + " --allow-run-as-root --oversubscribe -np " +
                 std::to_string(ranks) + " ";
#endif
    command += test::cli_path() + " train --data " + (d / "train.h5").string() + " --val " +
               (d / "val.h5").string() + " --out " + (d / out).string() +
               " --net_channels 16 --clusters 8 --net_depth 4 --train_batch_size 4"
               " --val_intv 100 --device vulkan --threads 1 " + extra + " 2>&1";
    return checked(test::run_shell(command));
  }

  // Under ctest the ranks run with OANET_VALIDATION=1, which echoes every message: none may come.
  static CliResult checked(CliResult r) {
    EXPECT_EQ(r.output.find("vulkan validation"), std::string::npos) << r.output;
    return r;
  }

  // The step, the losses, precision and recall of every row of training_log.csv. Not the logged
  // L2 of E: like --compare-cpu, which leaves it out, it is no function two runs can agree on
  // where a sample's eight-point problem is degenerate (an untrained model's often is).
  static std::vector<std::vector<double>> log_rows(const std::string& out) {
    std::ifstream in(*dir_ / out / "training_log.csv");
    std::string line, cell;
    std::getline(in, line);
    std::vector<bool> kept;
    for (std::stringstream header(line); std::getline(header, cell, ',');)
      kept.push_back(cell == "step" || cell == "loss" || cell.rfind("classif_", 0) == 0 ||
                     cell.rfind("geo_", 0) == 0 || cell.rfind("precision_", 0) == 0 ||
                     cell.rfind("recall_", 0) == 0);
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
      std::vector<double> row;
      std::stringstream cells(line);
      for (std::size_t column = 0; std::getline(cells, cell, ','); ++column)
        if (column < kept.size() && kept[column]) row.push_back(std::stod(cell));
      rows.push_back(row);
    }
    return rows;
  }

  static Checkpoint last(const std::string& out) {
    return load_checkpoint((*dir_ / out / "checkpoint_last.h5").string());
  }

  static fs::path* dir_;
};
fs::path* DataParallel::dir_ = nullptr;

void expect_same_losses(const std::vector<std::vector<double>>& a,
                        const std::vector<std::vector<double>>& b, std::size_t first_row = 0) {
  ASSERT_EQ(a.size(), b.size() - first_row);
  for (std::size_t r = 0; r < a.size(); ++r) {
    ASSERT_EQ(a[r].size(), b[r + first_row].size());
    EXPECT_EQ(a[r][0], b[r + first_row][0]) << "step column";
    for (std::size_t c = 1; c < a[r].size(); ++c)
      EXPECT_NEAR(a[r][c], b[r + first_row][c], kLossTolerance * std::max(1.0, std::abs(a[r][c])))
          << "step " << a[r][0] << " column " << c;
  }
}

// The largest per-tensor max|a − b| / max|b| over the tensors of |table|, with --compare-cpu's
// floor for tensors whose gradient is rounding noise (1e-3 of the largest: BatchNorm makes the
// bias before it have none).
double worst_tensor_difference(const TensorTable& table, const std::vector<float>& a,
                               const std::vector<float>& b, std::string& worst) {
  EXPECT_EQ(a.size(), b.size());
  double arena_scale = 0;
  for (float v : b) arena_scale = std::max(arena_scale, std::abs(double(v)));
  double e = 0;
  for (const TensorSpec& spec : table.specs()) {
    double diff = 0, scale = 1e-3 * arena_scale;
    for (std::size_t i = spec.offset; i < spec.offset + spec.size && i < a.size(); ++i) {
      diff = std::max(diff, std::abs(double(a[i]) - double(b[i])));
      scale = std::max(scale, std::abs(double(b[i])));
    }
    if (diff / scale > e) worst = spec.name;
    e = std::max(e, diff / scale);
  }
  return e;
}

// After the first step: the same running statistics, and the same global gradient (Adam's first
// moment is then 0.1 × the gradient), tensor by tensor.
void expect_same_first_step(const Checkpoint& a, const Checkpoint& b, const Tolerances& rule) {
  ASSERT_EQ(a.global_step, 1);
  ASSERT_EQ(b.global_step, 1);
  const ModelTables tables = build_model_tables(a.config);
  std::string worst;
  EXPECT_LT(worst_tensor_difference(tables.parameters, a.adam.m, b.adam.m, worst),
            rule.gradients) << "gradient of " << worst;
  EXPECT_LT(worst_tensor_difference(tables.buffers, a.state.buffers, b.state.buffers, worst),
            rule.statistics) << worst;
  EXPECT_EQ(a.state.num_batches_tracked, b.state.num_batches_tracked);
}

// One global batch of 4 on 2 ranks (2 pairs each) is the step of 1 rank on the 4: the same
// gradients and statistics after the first step, and the same losses for three steps.
void expect_two_ranks_train_as_one(const std::string& precision) {
  const std::string one = "one_" + precision, two = "two_" + precision;
  const std::string first = " --save_intv 1 --precision " + precision + " --train_iter 1";
  ASSERT_EQ(DataParallel::train(0, one, first).exit_code, 0);
  const CliResult r = DataParallel::train(2, two, first);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rank 1 of 2"), std::string::npos) << r.output;
  expect_same_first_step(DataParallel::last(two), DataParallel::last(one), tolerances(precision));
  const std::string more = " --save_intv 1 --precision " + precision + " --train_iter 3 --resume";
  ASSERT_EQ(DataParallel::train(0, one, more).exit_code, 0);
  ASSERT_EQ(DataParallel::train(2, two, more).exit_code, 0);
  expect_same_losses(DataParallel::log_rows(two), DataParallel::log_rows(one));
}

}  // namespace

TEST_F(DataParallel, TwoRanksTrainAsOneRankInTheFastMode) { expect_two_ranks_train_as_one("fast"); }

TEST_F(DataParallel, TwoRanksTrainAsOneRankInTheExactMode) { expect_two_ranks_train_as_one("exact"); }

TEST_F(DataParallel, TheOrderedReductionGivesTheSameBitsEveryRun) {
  for (const char* out : {"ordered_a", "ordered_b"})
    ASSERT_EQ(train(2, out, " --train_iter 2 --save_intv 2").exit_code, 0);
  const Checkpoint a = last("ordered_a"), b = last("ordered_b");
  EXPECT_EQ(a.state.parameters, b.state.parameters);
  EXPECT_EQ(a.state.buffers, b.state.buffers);
  EXPECT_EQ(a.adam.m, b.adam.m);
  EXPECT_EQ(a.adam.v, b.adam.v);
}

TEST_F(DataParallel, TheMpiReductionTrainsAsTheOrderedOne) {
  ASSERT_EQ(train(2, "mpi_ordered", " --train_iter 1 --save_intv 1").exit_code, 0);
  const CliResult r = train(2, "mpi_tree", " --train_iter 1 --save_intv 1 --reduction mpi");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_losses(log_rows("mpi_tree"), log_rows("mpi_ordered"));
  expect_same_first_step(last("mpi_tree"), last("mpi_ordered"), tolerances("fast"));
}

// Two ranks to step 2, then one rank from their checkpoint to step 4: the trajectory of one
// uninterrupted rank.
TEST_F(DataParallel, ResumingWithAnotherRankCountContinuesTheSameTrajectory) {
  ASSERT_EQ(train(0, "straight", " --train_iter 4 --save_intv 2").exit_code, 0);
  ASSERT_EQ(train(2, "switched", " --train_iter 2 --save_intv 2").exit_code, 0);
  const CliResult resumed = train(0, "switched", " --train_iter 4 --save_intv 2 --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  expect_same_losses(log_rows("switched"), log_rows("straight"));
  EXPECT_EQ(last("switched").global_step, 4);
}

// --compare-cpu on rank 0 checks the global step against the CPU reference on the global batch.
TEST_F(DataParallel, CompareCpuChecksTheGlobalStep) {
  const CliResult r = train(2, "compared", " --train_iter 2 --save_intv 2 --compare-cpu 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(*dir_ / "compared" / "compare_cpu.csv"));
}

TEST_F(DataParallel, AHungRankIsNamedAndEveryRankStopsWithExitFive) {
  const CliResult r = train(2, "hung", " --train_iter 6 --save_intv 2 --rank-timeout 8",
                            "OANET_RANK_FAULT=hang@3:1 timeout 120");
  EXPECT_EQ(r.exit_code, 5) << r.output;
  EXPECT_NE(r.output.find("no answer from rank 1 within 8 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("step 3"), std::string::npos) << r.output;
  EXPECT_EQ(last("hung").global_step, 2);  // the last checkpoint before the hang loads
}

TEST_F(DataParallel, AKilledRankEndsTheJobAndTheLastCheckpointLoads) {
  const CliResult r = train(2, "killed", " --train_iter 6 --save_intv 2",
                            "OANET_RANK_FAULT=exit@3:1 timeout 120");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.exit_code, 124) << "the job hung: " << r.output;  // timeout(1) ended it
  EXPECT_NE(r.output.find("rank 1"), std::string::npos) << r.output;
  EXPECT_EQ(last("killed").global_step, 2);
}

// SIGTERM reaching one rank stops every rank after the same step, and the job exits with the
// signal's code on each (it was 128: rank 0, which had no signal of its own, added 0).
TEST_F(DataParallel, ASignalToOneRankIsTheJobsExitCode) {
  const CliResult r = train(2, "terminated", " --train_iter 20 --save_intv 100",
                            "OANET_RANK_FAULT=term@2:1 timeout 120");
  EXPECT_EQ(r.exit_code, 143) << r.output;
  EXPECT_NE(r.output.find("stopped by SIGTERM"), std::string::npos) << r.output;
  EXPECT_EQ(last("terminated").global_step, 3);  // step 2 ran, then every rank stopped
}

TEST_F(DataParallel, ABatchThatDoesNotSplitEquallyIsAUsageError) {
  const CliResult r = train(2, "uneven", " --train_iter 1 --train_batch_size 3");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("multiple of the rank count"), std::string::npos) << r.output;
}

TEST_F(DataParallel, TheCpuReferenceDoesNotRunAsRanks) {
  const CliResult r = train(2, "cpu", " --train_iter 1 --device cpu");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("runs on Vulkan devices"), std::string::npos) << r.output;
}

// The benchmark's figures: one rank has no collective; two have the expected count: per step one
// exchange per training-mode BatchNorm forward and one per backward, the gradient and the report.
TEST_F(DataParallel, BenchTrainParallelReportsTheCollectivesOfAStep) {
  const std::string bench = test::cli_path() +
                            " bench train-parallel --batch 2 --points 200 --net_channels 16"
                            " --clusters 8 --net_depth 4 --steps 1 --json";
  const CliResult one = checked(test::run_shell(bench));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const nlohmann::json single = nlohmann::json::parse(one.output);
  EXPECT_EQ(single["ranks"], 1);
  EXPECT_EQ(single["collectives_per_step"], 0);
#ifdef OANET_MPIEXEC
  const CliResult two = checked(test::run_shell(std::string(OANET_MPIEXEC) +
                                                " --allow-run-as-root --oversubscribe -np 2 " +
                                                bench));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const nlohmann::json pair = nlohmann::json::parse(two.output);
  EXPECT_EQ(pair["ranks"], 2);
  const int norms = static_cast<int>(pair["collectives_per_step"]) - 2;
  EXPECT_GT(norms, 0);
  EXPECT_EQ(norms % 2, 0) << "a forward and a backward exchange per BatchNorm";
  EXPECT_GT(pair["collective_share"], 0.0);
  EXPECT_LT(pair["collective_share"], 1.0);
  EXPECT_GT(pair["pairs_per_s"], 0.0);
#endif
}

TEST_F(DataParallel, CommandsThatAreNotRanksRefuseMpirun) {
#ifdef OANET_MPIEXEC
  const CliResult r = test::run_shell(std::string(OANET_MPIEXEC) +
                                      " --allow-run-as-root --oversubscribe -np 2 " +
                                      test::cli_path() + " devices 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("runs as one process"), std::string::npos) << r.output;
#endif
}

}  // namespace oanet
