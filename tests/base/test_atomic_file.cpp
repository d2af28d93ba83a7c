// base/atomic_file.h: replacing a file is all or nothing and leaves no temporary behind.
#include "base/atomic_file.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::expect_error_naming;
using test::TempPath;

std::string contents_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t entries_in(const std::string& folder) {
  std::size_t count = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(folder)) ++count;
  return count;
}

// A fresh folder holding "report.json" with "old" in it.
class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(folder_.str());
    std::ofstream(target_) << "old";
  }
  TempPath folder_{""};
  const std::string target_ = folder_.str() + "/report.json";
};

TEST_F(AtomicFileTest, CommitReplacesTheTargetAndLeavesNoTemporary) {
  std::ofstream(target_ + ".tmp") << "torn write of a killed run";
  const std::string binary("new\0contents\n", 13);
  write_file_atomically(target_, binary);
  EXPECT_EQ(contents_of(target_), binary);
  EXPECT_FALSE(std::filesystem::exists(target_ + ".tmp"));
  EXPECT_EQ(entries_in(folder_.str()), 1u);
}

TEST_F(AtomicFileTest, AbandonedWriteLeavesTheOldFileAndNoTemporary) {
  {
    AtomicFile file(target_);
    std::ofstream(file.temporary()) << "half written";
    ASSERT_TRUE(std::filesystem::exists(file.temporary()));
  }  // an error on the way: never committed
  EXPECT_EQ(contents_of(target_), "old");
  EXPECT_EQ(entries_in(folder_.str()), 1u);
}

TEST_F(AtomicFileTest, FailedCommitLeavesTheOldFileAndNamesIt) {
  AtomicFile file(target_);
  std::ofstream(file.temporary()) << "written, then lost";
  file.abandon();
  expect_error_naming([&] { file.commit(); }, {target_, std::strerror(ENOENT)});
  EXPECT_EQ(contents_of(target_), "old");
  EXPECT_EQ(entries_in(folder_.str()), 1u);
}

// A file that processes running at once share (the matmul tuning cache): each writer has its own
// temporary, so interleaved writes never mix; the last commit wins and no temporary is left.
TEST_F(AtomicFileTest, ManyWritersEachWriteTheirOwnTemporary) {
  AtomicFile first(target_, Writers::kManyProcesses);
  AtomicFile second(target_, Writers::kManyProcesses);
  ASSERT_NE(first.temporary(), second.temporary());
  EXPECT_EQ(std::filesystem::path(first.temporary()).extension(), ".tmp");
  write_new_file(first.temporary(), "first", target_);
  write_new_file(second.temporary(), "second", target_);
  first.commit();
  EXPECT_EQ(contents_of(target_), "first");
  second.commit();
  EXPECT_EQ(contents_of(target_), "second");
  EXPECT_EQ(entries_in(folder_.str()), 1u);
  // One writer, the default, keeps the fixed name that a later run overwrites.
  EXPECT_EQ(AtomicFile(target_).temporary(), target_ + ".tmp");
}

TEST_F(AtomicFileTest, WriteIntoAMissingFolderFailsNamingThePath) {
  const std::string path = folder_.str() + "/absent/report.json";
  expect_error_naming([&] { write_file_atomically(path, "{}"); },
                      {path, std::strerror(ENOENT)});
  EXPECT_EQ(entries_in(folder_.str()), 1u);
}

}  // namespace
}  // namespace oanet
