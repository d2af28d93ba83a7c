// compare_cpu.csv: one row per --compare-cpu step with the four relative differences and the
// tolerance they were held to. Kept across --resume like the training log.
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "host/core/append_file.h"
#include "host/train/backend_comparison.h"

namespace oanet {

class CompareLog {
 public:
  // Starts afresh when |resume_step| < 0, else keeps the rows of steps before it (a missing file
  // is then started afresh: the resumed run may not have compared before).
  CompareLog(std::string path, std::int64_t resume_step);
  void append(const ComparisonResult& result, double tolerance);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::optional<AppendFile> out_;  // after the rewrite
};

}  // namespace oanet
