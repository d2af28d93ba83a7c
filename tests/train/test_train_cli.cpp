// `oanet train` as users run it: exit codes that mean something, errors that name the input, and
// the files of a run (with --compare-cpu on the CPU backend).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/cli_run.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

using test::CliResult;

CliResult train_cli(const std::string& args) { return test::run_cli("train " + args); }

TEST(TrainCli, MissingRequiredOptionIsAUsageError) {
  const CliResult r = train_cli("--val v.h5 --out o");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--data"), std::string::npos) << r.output;
}

TEST(TrainCli, MissingDataFileIsBadInputNamingTheFile) {
  test::TempDir dir;
  const std::string missing = dir.file("nope.h5");
  const CliResult r = train_cli("--device cpu --data " + missing + " --val " + missing + " --out " +
                                dir.file("run"));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("nope.h5"), std::string::npos) << r.output;
}

TEST(TrainCli, PrecisionTheDeviceCannotRunIsAUsageError) {
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir);
  for (const std::string combination :
       {"--device cpu --precision exact", "--device cpu --precision half",
        "--device vulkan --precision double", "--device vulkan --precision float"}) {
    const CliResult r = train_cli(combination + " --data " + o.train_sets[0].path + " --val " +
                                  o.val_path + " --out " + o.out_dir);
    EXPECT_EQ(r.exit_code, 2) << combination << ": " << r.output;
    EXPECT_NE(r.output.find("--precision"), std::string::npos) << r.output;
  }
}

// The tolerance column of the first comparison in |run_dir|'s compare_cpu.csv.
std::string logged_tolerance(const std::string& run_dir) {
  std::ifstream csv(run_dir + "/compare_cpu.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  return row.substr(row.rfind(',') + 1);
}

// A short Vulkan run in each precision mode, every step checked against the CPU reference with
// the mode's default --compare-tol (0.1; 0.3 in half mode, docs/training.md), which the log
// records. Half mode is skipped where the device lacks float16 maps (exit 2, saying so).
TEST(TrainCli, VulkanRunInEachPrecisionPassesCompareCpu) {
  for (const auto& [mode, tolerance] : std::vector<std::pair<std::string, std::string>>{
           {"fast", "1.000e-01"}, {"exact", "1.000e-01"}, {"half", "3.000e-01"}}) {
    test::TempDir dir;
    const TrainOptions o = test::small_run(dir);
    const CliResult r =
        train_cli("--device vulkan --precision " + mode + " --data " + o.train_sets[0].path +
                  " --val " + o.val_path + " --out " + o.out_dir +
                  " --net_channels 16 --clusters 8 --net_depth 4"
                  " --train_batch_size 4 --train_iter 4 --val_intv 2 --save_intv 2"
                  " --loss_essential_init_iter 1 --compare-cpu 1");
    if (r.exit_code == 4) GTEST_SKIP() << r.output;
    if (mode == "half" && r.exit_code == 2 &&
        r.output.find("precision half needs") != std::string::npos)
      continue;
    EXPECT_EQ(r.exit_code, 0) << mode << ": " << r.output;
    EXPECT_NE(r.output.find("precision " + mode), std::string::npos) << r.output;
    EXPECT_EQ(logged_tolerance(o.out_dir), tolerance) << mode;
  }
}

TEST(TrainCli, ShortRunWithCompareCpuWritesEveryFile) {
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir);
  const CliResult r = train_cli("--device cpu --data " + o.train_sets[0].path + " --val " +
                                o.val_path + " --out " + o.out_dir +
                                " --net_channels 16 --clusters 8 --net_depth 4 --train_batch_size 4"
                                " --train_iter 4 --val_intv 2 --save_intv 2"
                                " --loss_essential_init_iter 1 --compare-cpu 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // --device cpu: the fast CPU network, checked against the CPU reference.
  EXPECT_NE(r.output.find("compare cpu fast vs cpu at step 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("validation after 4 steps"), std::string::npos) << r.output;
  for (const char* name : {"checkpoint_last.h5", "checkpoint_best.h5", "training_log.csv",
                           "training_curves.png", "compare_cpu.csv"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.out_dir) / name)) << name;
}

TEST(TrainCli, SeveralWeightedDataFilesInitAndSchedule) {
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir, 16, 64);
  const std::string second = dir.file("second.h5");
  test::write_synthetic(second, 8, 64, 5);
  const std::string model =
      " --net_channels 16 --clusters 8 --net_depth 4 --train_batch_size 4"
      " --train_iter 2 --val_intv 2 --save_intv 2 --device cpu --threads 1";
  const std::string data = " --data " + o.train_sets[0].path + ":3 --data " + second + ":1";
  const CliResult first = train_cli(data + " --val " + o.val_path + " --out " + o.out_dir + model +
                                    " --select f1 --lr_schedule cosine --lr_min 1e-4");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("best validation f1"), std::string::npos) << first.output;

  const CliResult init = train_cli(data + " --val " + o.val_path + " --out " + dir.file("ft") +
                                   model + " --init " + o.out_dir + "/checkpoint_last.h5");
  EXPECT_EQ(init.exit_code, 0) << init.output;
  const CliResult mismatch =
      train_cli(data + " --val " + o.val_path + " --out " + dir.file("bad") + model +
                " --use_ratio 2 --init " + o.out_dir + "/checkpoint_last.h5");
  EXPECT_EQ(mismatch.exit_code, 3) << mismatch.output;
  EXPECT_NE(mismatch.output.find("--init: side channels is 1"), std::string::npos)
      << mismatch.output;

  const CliResult bad_weight = train_cli(" --data " + o.train_sets[0].path + ":-2 --val " +
                                         o.val_path + " --out " + dir.file("w") + model);
  EXPECT_EQ(bad_weight.exit_code, 2) << bad_weight.output;  // a bad option value
  EXPECT_NE(bad_weight.output.find(":-2"), std::string::npos) << bad_weight.output;
  const CliResult bad_select = train_cli(data + " --val " + o.val_path + " --out " + dir.file("s") +
                                         model + " --select map10");
  EXPECT_EQ(bad_select.exit_code, 2) << bad_select.output;
}

}  // namespace
}  // namespace oanet
