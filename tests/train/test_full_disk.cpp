// Issue #12, "Why" 1, 3 and 4: a full disk, a read-only file system or a path under a file. The
// command exits 3 naming the path and the system's reason, the existing output (the last good
// checkpoint above all) is untouched, and no .tmp is left. Before: exit 139 with a torn
// checkpoint_last.h5, a 0-byte eval report after "wrote", exit 1 "filesystem error".
// As root, on a small tmpfs mounted by the test; otherwise (and also as root) the same path by
// fault injection (OANET_FAULT_COMMIT, base/atomic_file.h).
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/statvfs.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "host/core/checkpoint.h"
#include "host/data/dataset.h"
#include "host/train/trainer.h"
#include "tests/support/cli_run.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

using test::CliResult;

CliResult oanet(const std::string& arguments, const std::string& environment = "") {
  return test::run_cli_with_env(environment, arguments);
}

std::string train_arguments(const TrainOptions& o, const std::string& out, int steps) {
  return "train --device cpu --data " + o.train_sets[0].path + " --val " + o.val_path + " --out " + out +
         " --net_channels 8 --clusters 4 --net_depth 4 --train_batch_size 2 --val_intv 1000000"
         " --save_intv 1 --val_pairs 1 --train_iter " + std::to_string(steps);
}

void expect_no_temporary(const std::string& folder) {
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

void expect_failed_naming(const CliResult& r, const std::string& path, const std::string& reason) {
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(path), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(reason), std::string::npos) << r.output;
}

// A 1000 KB tmpfs at a fresh folder, unmounted with the object; skips the test when the
// system does not let us mount (not root, or a container without the capability).
class SmallDisk {
 public:
  explicit SmallDisk(const std::string& folder) : folder_(folder) {
    std::filesystem::create_directories(folder_);
    mounted_ = ::mount("tmpfs", folder_.c_str(), "tmpfs", 0, "size=1000k") == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount(folder_.c_str());
  }
  bool mounted() const { return mounted_; }
  const std::string& folder() const { return folder_; }
  // Fills the disk until at most |leave| bytes are free.
  void fill(std::uintmax_t leave) const {
    struct statvfs s {};
    ASSERT_EQ(::statvfs(folder_.c_str(), &s), 0);
    const std::uintmax_t free = s.f_bavail * s.f_frsize;
    if (free > leave)
      std::ofstream(folder_ + "/filler", std::ios::binary) << std::string(free - leave, 'x');
  }
  void make_read_only() const {
    ASSERT_EQ(::mount("tmpfs", folder_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=1000k"),
              0);
  }

 private:
  std::string folder_;
  bool mounted_ = false;
};

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    o_ = test::small_run(dir_, 8, 32);
    if (!disk_.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (not root?); FaultInjection "
                                          "covers the same path";
  }
  test::TempDir dir_;
  TrainOptions o_;
  SmallDisk disk_{dir_.file("disk")};
};

TEST_F(FullDisk, TheLastGoodCheckpointSurvivesAndTrainingStopsClearly) {
  const std::string out = disk_.folder() + "/run";
  ASSERT_EQ(oanet(train_arguments(o_, out, 1)).exit_code, 0);
  disk_.fill(48 * 1024);  // the log still fits, a checkpoint does not
  const CliResult r = oanet(train_arguments(o_, out, 4) + " --resume");
  expect_failed_naming(r, out, "No space left on device");
  EXPECT_EQ(load_checkpoint(last_checkpoint_path(out)).global_step, 1);
  expect_no_temporary(disk_.folder());
}

TEST_F(FullDisk, SynthAndEvalKeepTheirOldOutputs) {
  const std::string data = disk_.folder() + "/s.h5", json = disk_.folder() + "/r.json";
  ASSERT_EQ(oanet("synth " + data + " --pairs 2 --points 16").exit_code, 0);
  ASSERT_EQ(oanet("eval " + data + " --baseline-only --json " + json).exit_code, 0);
  const auto json_size = std::filesystem::file_size(json);
  disk_.fill(0);
  expect_failed_naming(oanet("synth " + data + " --pairs 40 --points 400"), data,
                       "No space left on device");
  EXPECT_EQ(Dataset(data).size(), 2);
  const CliResult r = oanet("eval " + data + " --baseline-only --json " + json);
  expect_failed_naming(r, json, "No space left on device");
  EXPECT_EQ(r.output.find("wrote"), std::string::npos) << r.output;
  EXPECT_EQ(std::filesystem::file_size(json), json_size);
  expect_no_temporary(disk_.folder());
}

TEST_F(FullDisk, AReadOnlyFileSystemIsNamed) {
  disk_.make_read_only();
  expect_failed_naming(oanet(train_arguments(o_, disk_.folder() + "/run", 1)),
                       disk_.folder() + "/run", "Read-only file system");
  expect_failed_naming(oanet("synth " + disk_.folder() + "/s.h5 --pairs 2 --points 16"),
                       disk_.folder() + "/s.h5", "Read-only file system");
}

// No mount needed: the same failures by fault injection and by a path under a file.
class FaultInjection : public ::testing::Test {
 protected:
  test::TempDir dir_;
  TrainOptions o_ = test::small_run(dir_, 8, 32);
};

// Commits of a run: 1 the log, then per step the checkpoint and the curves; the 4th is the
// checkpoint of step 2.
TEST_F(FaultInjection, AFailedCheckpointCommitKeepsTheLastGoodOne) {
  const std::string out = dir_.file("run");
  const CliResult r = oanet(train_arguments(o_, out, 4), "OANET_FAULT_COMMIT=4");
  expect_failed_naming(r, last_checkpoint_path(out), "No space left on device");
  EXPECT_EQ(load_checkpoint(last_checkpoint_path(out)).global_step, 1);
  expect_no_temporary(out);
}

TEST_F(FaultInjection, APathUnderAFileIsNamed) {
  const std::string file = dir_.file("afile");
  std::ofstream(file) << "x";
  expect_failed_naming(oanet(train_arguments(o_, file + "/sub", 1)), file + "/sub",
                       "Not a directory");
  expect_failed_naming(oanet("synth " + file + "/s.h5 --pairs 2 --points 16"), file + "/s.h5",
                       "Not a directory");
}

}  // namespace
}  // namespace oanet
