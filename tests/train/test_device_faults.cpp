// Device faults during `oanet train --device vulkan` (the real binary, OANET_FAULT from
// runtime/fault_injection.h): a lost device or a failed submit mid-run ends the run with exit 4
// and a message naming the fault, a failed device allocation with exit 3; in every case the last
// checkpoint written before the fault loads, no temporary is left behind, and an existing
// checkpoint is never touched by a run that fails. Skipped without a Vulkan device.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "host/core/checkpoint.h"
#include "host/train/trainer.h"
#include "runtime/context.h"
#include "runtime/errors.h"
#include "tests/support/cli_run.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

bool have_vulkan() {
  try {
    rt::Context context;
    return true;
  } catch (const rt::DeviceUnavailable&) {
    return false;
  }
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool has_temporary(const std::string& dir) {
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".tmp") return true;
  return false;
}

class DeviceFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_vulkan()) GTEST_SKIP() << "no Vulkan device";
    test::write_synthetic(dir_.file("train.h5"), 8, 48, 11);
    test::write_synthetic(dir_.file("val.h5"), 2, 48, 12);
  }
  void TearDown() override { unsetenv("OANET_FAULT"); }

  // `oanet train` on Vulkan, checkpointing every step, with OANET_FAULT=|fault| (empty: none).
  test::CliResult train(const std::string& fault, int iterations, bool resume = false) {
    if (fault.empty()) unsetenv("OANET_FAULT");
    else setenv("OANET_FAULT", fault.c_str(), 1);
    return test::run_cli("train --device vulkan --data " + dir_.file("train.h5") + " --val " +
                         dir_.file("val.h5") + " --out " + run_dir() +
                         " --net_channels 8 --clusters 4 --net_depth 4 --train_batch_size 2"
                         " --train_iter " + std::to_string(iterations) +
                         " --save_intv 1 --val_intv 1000" + (resume ? " --resume" : ""));
  }
  std::string run_dir() const { return dir_.file("run"); }
  std::string last() const { return last_checkpoint_path(run_dir()); }

  test::TempDir dir_;
};

// Submissions per training step are the runtime's business; a fault far enough in lands after
// the first checkpoint, which is what the test checks rather than assumes.
constexpr int kLateSubmission = 40;

TEST_F(DeviceFaults, ALostDeviceEndsTheRunWithExit4AndTheLastCheckpointIntact) {
  const test::CliResult r = train("device_lost@" + std::to_string(kLateSubmission), 1000);
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("OANET_FAULT=device_lost@"), std::string::npos) << r.output;
  const Checkpoint c = load_checkpoint(last());
  EXPECT_GE(c.global_step, 1) << "the fault came before any checkpoint: raise kLateSubmission";
  EXPECT_LT(c.global_step, 1000);
  EXPECT_FALSE(has_temporary(run_dir()));
}

TEST_F(DeviceFaults, AFailedSubmitEndsTheRunWithExit4AndTheLastCheckpointIntact) {
  const test::CliResult r = train("submit@" + std::to_string(kLateSubmission), 1000);
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("vkQueueSubmit failed"), std::string::npos) << r.output;
  const Checkpoint c = load_checkpoint(last());
  EXPECT_GE(c.global_step, 1);
  EXPECT_FALSE(has_temporary(run_dir()));
}

TEST_F(DeviceFaults, OutOfDeviceMemoryIsExit3AndLeavesTheCheckpointUntouched) {
  ASSERT_EQ(train("", 2).exit_code, 0);
  const std::string before = read_bytes(last());
  const test::CliResult r = train("oom@1", 4, /*resume=*/true);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("out of device memory"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("OANET_FAULT=oom@1"), std::string::npos) << r.output;
  EXPECT_EQ(read_bytes(last()), before) << "a failed run rewrote the checkpoint";
  EXPECT_EQ(load_checkpoint(last()).global_step, 2);
  EXPECT_FALSE(has_temporary(run_dir()));
}

}  // namespace
}  // namespace oanet
