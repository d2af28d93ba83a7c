// A temporary file or folder path for a test, unique per object and removed with it.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace oanet::test {

// A fresh path under the system temp folder, named after the running test; nothing is created.
class TempPath {
 public:
  explicit TempPath(const std::string& suffix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("oanet_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()) + "_" + std::to_string(next_id()) + suffix);
    std::filesystem::remove_all(path_);
  }
  ~TempPath() { std::filesystem::remove_all(path_); }
  std::string str() const { return path_.string(); }

 private:
  // Several temporary paths in one test must differ.
  static int next_id() {
    static int id = 0;
    return id++;
  }

  std::filesystem::path path_;
};

}  // namespace oanet::test
