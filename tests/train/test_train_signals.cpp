// Issue #12, "Why" 6 (and #30: SIGHUP, SIGUSR1): SIGINT, SIGTERM, SIGHUP and SIGUSR1 during
// `oanet train` (the real binary, as a child process). The first signal ends the step under way,
// writes checkpoint_last.h5, prints how to --resume and exits 128 + the signal; a second exits at
// once. Either way the checkpoint loads and
// no .tmp is left behind. They used to kill training with no message.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "host/core/checkpoint.h"
#include "host/train/trainer.h"
#include "tests/train/train_test_util.h"

extern char** environ;

namespace oanet {
namespace {

// `oanet train` that would run for hours, saving rarely; its output goes to |log|.
pid_t spawn_train(const TrainOptions& o, const std::string& log) {
  std::vector<std::string> args = {OANET_CLI_PATH, "train", "--device", "cpu", "--data",
                                   o.train_sets[0].path, "--val", o.val_path, "--out", o.out_dir,
                                   "--net_channels", "8", "--clusters", "4", "--net_depth", "4",
                                   "--train_batch_size", "2", "--train_iter", "1000000",
                                   "--save_intv", "100000", "--val_intv", "1000000"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

// Lines in |path| (0 when it does not exist yet).
int lines_in(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// Waits until the training log has |rows| step rows (after its header).
bool wait_for_steps(const std::string& log, int rows, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (lines_in(log) >= rows + 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::string text_of(const std::string& path) {
  std::stringstream s;
  s << std::ifstream(path).rdbuf();
  return s.str();
}

void expect_no_temporary(const std::string& folder) {
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

std::string name_of(int signal) {
  return signal == SIGINT    ? "SIGINT"
         : signal == SIGTERM ? "SIGTERM"
         : signal == SIGHUP  ? "SIGHUP"
                             : "SIGUSR1";
}

class TrainSignals : public ::testing::TestWithParam<int> {};

TEST_P(TrainSignals, FirstSignalCheckpointsAndSaysHowToResume) {
  const int signal = GetParam();
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir, 8, 32);
  const std::string output = dir.file("out.txt");
  const pid_t pid = spawn_train(o, output);
  ASSERT_GT(pid, 0);
  const std::string log = o.out_dir + "/training_log.csv";
  ASSERT_TRUE(wait_for_steps(log, 2, 60)) << text_of(output);
  kill(pid, signal);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string printed = text_of(output);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal: " << printed;
  EXPECT_EQ(WEXITSTATUS(status), 128 + signal) << printed;
  EXPECT_NE(printed.find("stopped by " + name_of(signal)), std::string::npos) << printed;
  EXPECT_NE(printed.find("--resume"), std::string::npos) << printed;
  EXPECT_NE(printed.find("checkpoint_last.h5"), std::string::npos) << printed;
  const Checkpoint c = load_checkpoint(last_checkpoint_path(o.out_dir));
  EXPECT_GE(c.global_step, 2);
  EXPECT_EQ(c.global_step, lines_in(log) - 1) << "the checkpoint holds the last logged step";
  expect_no_temporary(o.out_dir);
}

// Two signals back to back: the second must not wait for the checkpoint, nor tear it.
TEST_P(TrainSignals, SecondSignalExitsAtOnceWithoutATemporary) {
  const int signal = GetParam();
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir, 8, 32);
  const std::string output = dir.file("out.txt");
  for (int delay_us : {0, 300, 3000}) {
    const pid_t pid = spawn_train(o, output);
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(wait_for_steps(o.out_dir + "/training_log.csv", 1, 60)) << text_of(output);
    kill(pid, signal);
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    kill(pid, signal);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << text_of(output);
    EXPECT_EQ(WEXITSTATUS(status), 128 + signal) << text_of(output);
    expect_no_temporary(o.out_dir);
    const std::string last = last_checkpoint_path(o.out_dir);
    if (std::filesystem::exists(last)) load_checkpoint(last);  // old or new, never torn
    std::filesystem::remove_all(o.out_dir);
  }
}

// SIGHUP: the terminal of the run was closed; SIGUSR1: a scheduler's warning (issue #30: each
// ended training unsaved).
INSTANTIATE_TEST_SUITE_P(StopSignals, TrainSignals,
                         ::testing::Values(SIGINT, SIGTERM, SIGHUP, SIGUSR1),
                         [](const auto& info) { return name_of(info.param); });

}  // namespace
}  // namespace oanet
