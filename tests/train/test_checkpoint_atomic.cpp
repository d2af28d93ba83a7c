// Checkpoints are written atomically: `oanet train` killed with SIGKILL at arbitrary moments
// (checkpointing every step, so most kills land during or near a save) always leaves a
// checkpoint_last.h5 that loads, and --resume goes on from it. A stale temporary from a killed
// save is ignored.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "host/core/checkpoint.h"
#include "host/train/trainer.h"
#include "tests/train/train_test_util.h"

extern char** environ;

namespace oanet {
namespace {

pid_t spawn_train(const TrainOptions& o, bool resume) {
  std::vector<std::string> args = {OANET_CLI_PATH, "train", "--device", "cpu",
                                   "--data", o.train_sets[0].path, "--val", o.val_path,
                                   "--out", o.out_dir, "--net_channels", "16",
                                   "--clusters", "8", "--net_depth", "4",
                                   "--train_batch_size", "4", "--train_iter", "100000",
                                   "--save_intv", "1", "--val_intv", "1000000",
                                   "--loss_essential_init_iter", "3"};
  if (resume) args.push_back("--resume");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

// Waits until |path| exists (the first save) or |seconds| pass.
bool wait_for(const std::string& path, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (std::filesystem::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(AtomicCheckpoint, LastCheckpointLoadsAfterAKillAtAnyMoment) {
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir);
  const std::string last = last_checkpoint_path(o.out_dir);
  std::int64_t previous_step = 0;
  // Kill delays after the first save, spread over a few steps (one step is some 10-100 ms).
  const int delays_ms[] = {0, 7, 23, 41, 66, 97};
  for (int round = 0; round < 6; ++round) {
    const pid_t pid = spawn_train(o, /*resume=*/round > 0);
    ASSERT_GT(pid, 0);
    if (round == 0) {
      ASSERT_TRUE(wait_for(last, 60)) << "no checkpoint after 60 s";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(150 + delays_ms[round]));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "oanet train exited on its own with " << status;

    const Checkpoint c = load_checkpoint(last);  // throws if torn
    EXPECT_GE(c.global_step, previous_step) << "round " << round;
    previous_step = c.global_step;
  }
  EXPECT_GT(previous_step, 0);
}

TEST(AtomicCheckpoint, AStaleTemporaryIsIgnoredOnResume) {
  test::TempDir dir;
  TrainOptions o = test::small_run(dir);
  o.iterations = 2;
  Trainer(o, test::cpu_backend(o), nullptr).run();
  // What a save killed half-way leaves behind: a truncated temporary next to the checkpoint.
  std::ofstream(last_checkpoint_path(o.out_dir) + ".tmp") << "\x89HDF\r\n truncated";

  o.resume = true;
  o.iterations = 3;
  const TrainingSummary summary = Trainer(o, test::cpu_backend(o), nullptr).run();
  EXPECT_EQ(summary.first_step, 2);
  EXPECT_EQ(load_checkpoint(last_checkpoint_path(o.out_dir)).global_step, 3);
}

}  // namespace
}  // namespace oanet
