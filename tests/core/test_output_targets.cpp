// Outputs that are not regular files (base/atomic_file.h) and outputs that are inputs
// (host/core/distinct_outputs.h). Devices are clones made with mknod in the test's folder (root
// only; skipped elsewhere), so that a regression replaces the clone and never the system's node.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>

#include "base/atomic_file.h"
#include "host/core/distinct_outputs.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

namespace fs = std::filesystem;
using test::expect_error_naming;

std::string contents_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t entries_in(const std::string& folder) {
  std::size_t count = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(folder)) ++count;
  return count;
}

mode_t type_of(const std::string& path) {
  struct stat info {};
  EXPECT_EQ(::lstat(path.c_str(), &info), 0) << path;
  return info.st_mode & S_IFMT;
}

// A folder for the targets and one for the in-place temporaries ($TMPDIR while the test runs).
class OutputTargets : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(folder_.str());
    fs::create_directories(temporaries_.str());
    const char* old = std::getenv("TMPDIR");
    old_tmpdir_ = old ? old : "";
    setenv("TMPDIR", temporaries_.str().c_str(), 1);
  }
  void TearDown() override {
    if (old_tmpdir_.empty())
      unsetenv("TMPDIR");
    else
      setenv("TMPDIR", old_tmpdir_.c_str(), 1);
  }
  std::string path(const std::string& name) const { return folder_.str() + "/" + name; }
  // A character device like /dev/|name| (major 1, |minor|) at path(name), or false (not root).
  bool clone_device(const std::string& name, unsigned minor) const {
    return ::mknod(path(name).c_str(), S_IFCHR | 0666, makedev(1, minor)) == 0;
  }

  test::TempPath folder_{""}, temporaries_{"_tmp"};
  std::string old_tmpdir_;
};

TEST_F(OutputTargets, FullDeviceIsWrittenInPlaceAndItsErrorReported) {
  if (!clone_device("full", 7)) GTEST_SKIP() << "mknod needs root: " << std::strerror(errno);
  expect_error_naming([&] { write_file_atomically(path("full"), "{\"ok\": true}"); },
                      {path("full"), "in place", std::strerror(ENOSPC)});
  EXPECT_EQ(type_of(path("full")), S_IFCHR);  // still the device, not a regular file
  EXPECT_EQ(entries_in(folder_.str()), 1u);
  EXPECT_EQ(entries_in(temporaries_.str()), 0u);  // the temporary is removed
}

TEST_F(OutputTargets, NullDeviceIsWrittenInPlace) {
  if (!clone_device("null", 3)) GTEST_SKIP() << "mknod needs root: " << std::strerror(errno);
  write_file_atomically(path("null"), "discarded");
  EXPECT_EQ(type_of(path("null")), S_IFCHR);
  EXPECT_EQ(entries_in(folder_.str()), 1u);
  EXPECT_EQ(entries_in(temporaries_.str()), 0u);
}

// A FIFO (or /dev/stdout piped) receives the bytes, and stays a FIFO.
TEST_F(OutputTargets, FifoIsWrittenInPlace) {
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  std::future<std::string> reader =
      std::async(std::launch::async, [&] { return contents_of(path("fifo")); });
  write_file_atomically(path("fifo"), "through the pipe\n");
  EXPECT_EQ(reader.get(), "through the pipe\n");
  EXPECT_EQ(type_of(path("fifo")), S_IFIFO);
  EXPECT_EQ(entries_in(temporaries_.str()), 0u);
}

// /dev/stdout is a link to /proc/self/fd/1; a link of the test's own stands in for it.
TEST_F(OutputTargets, LinkToAPipeIsWrittenInPlace) {
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  fs::create_symlink(path("fifo"), path("stdout"));
  std::future<std::string> reader =
      std::async(std::launch::async, [&] { return contents_of(path("fifo")); });
  write_file_atomically(path("stdout"), "{}\n");
  EXPECT_EQ(reader.get(), "{}\n");
  EXPECT_EQ(type_of(path("stdout")), S_IFLNK);
}

TEST_F(OutputTargets, LinkToAFileIsKeptAndTheFileReplaced) {
  std::ofstream(path("real.json")) << "old";
  fs::create_symlink(path("real.json"), path("link.json"));
  write_file_atomically(path("link.json"), "new");
  EXPECT_EQ(type_of(path("link.json")), S_IFLNK);
  EXPECT_EQ(contents_of(path("real.json")), "new");
  EXPECT_EQ(entries_in(folder_.str()), 2u);
}

// A cache at the program's own path: a FIFO or a link to /dev/zero there is replaced by the file
// (written in place, the FIFO would block every run and the link would never be repaired).
TEST_F(OutputTargets, AFileOfTheProgramsOwnReplacesAFifoOrALink) {
  ASSERT_EQ(::mkfifo(path("cache.json").c_str(), 0600), 0);
  fs::create_symlink("/dev/zero", path("link.json"));
  for (const char* name : {"cache.json", "link.json"}) {
    write_file_atomically(path(name), "{}\n", Writers::kManyProcesses, Owner::kProgram);
    EXPECT_EQ(type_of(path(name)), S_IFREG) << name;
    EXPECT_EQ(contents_of(path(name)), "{}\n") << name;
  }
  EXPECT_EQ(entries_in(folder_.str()), 2u);
}

TEST_F(OutputTargets, DistinctOutputsAreNotOneFile) {
  std::ofstream(path("a.txt")) << "a";
  fs::create_directories(path("sub"));
  expect_error_naming(
      [&] {
        check_outputs_are_distinct(
            {{"OUTPUT", path("new.h5")}, {"--pairs-out", path("sub/../new.h5")}});
      },
      {"OUTPUT", "--pairs-out", "are one file"});
  expect_error_naming(
      [&] {
        check_outputs_are_distinct({{"OUTPUT", path("a.txt")}, {"--json", path("a.txt")}});
      },
      {"are one file"});
  EXPECT_NO_THROW(check_outputs_are_distinct(
      {{"OUTPUT", path("a.txt")}, {"--pairs-out", path("b.txt")}, {"--json", ""}}));
}

TEST_F(OutputTargets, FolderIsRefusedBeforeAnyWork) {
  fs::create_directories(path("out.h5"));
  expect_error_naming([&] { AtomicFile file(path("out.h5")); }, {path("out.h5"), "a folder"});
  EXPECT_TRUE(fs::is_directory(path("out.h5")));
  EXPECT_EQ(entries_in(folder_.str()), 1u);
}

TEST_F(OutputTargets, OutputThatIsAnInputIsRefused) {
  std::ofstream(path("d.h5")) << "data";
  fs::create_directories(path("sub"));
  fs::create_hard_link(path("d.h5"), path("hard.h5"));
  fs::create_symlink(path("d.h5"), path("soft.h5"));
  for (const std::string& same :
       {path("d.h5"), path("sub/../d.h5"), path("hard.h5"), path("soft.h5")})
    expect_error_naming(
        [&] {
          check_outputs_are_not_inputs({{"--save-predictions", same}}, {{"DATA", path("d.h5")}});
        },
        {"--save-predictions", same, "DATA", path("d.h5"), "name another file"});
  EXPECT_EQ(contents_of(path("d.h5")), "data");
}

TEST_F(OutputTargets, DistinctOutputsPass) {
  std::ofstream(path("d.h5")) << "data";
  std::ofstream(path("other.h5")) << "other";
  EXPECT_NO_THROW(check_outputs_are_not_inputs(
      {{"--json", path("other.h5")},
       {"--draw", path("absent.png")},
       {"--json", ""},
       {"--json", "/dev/null"}},
      {{"DATA", path("d.h5")}, {"--checkpoint", ""}, {"IMG0", "/dev/null"}}));
}

}  // namespace
}  // namespace oanet
