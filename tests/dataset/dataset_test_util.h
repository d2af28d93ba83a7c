// Helpers for the dataset tests: temporary files, small valid pairs, and checks that an
// oanet::Error names everything it should.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>

#include "host/core/error.h"
#include "host/data/pair_record.h"
#include "host/data/synthetic_pairs.h"

namespace oanet::test {

// A fresh path under the system temp folder, unique per object; removed with the object.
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

// A small synthetic pair with |points| correspondences (deterministic).
inline PairRecord small_pair(std::int64_t points = 64, std::int64_t index = 0) {
  SynthOptions o;
  o.pairs = 1;
  o.points = o.min_points = points;
  o.outlier_min = o.outlier_max = 0.5;
  o.seed = 7;
  return synthesize_pair(o, index);
}

// Runs |f|, expects an oanet::Error, and checks that its message contains every one of |parts|.
inline void expect_error_naming(const std::function<void()>& f,
                                std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "expected oanet::Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const std::string& p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << "message '" << what << "' lacks '" << p << "'";
  }
}

}  // namespace oanet::test
