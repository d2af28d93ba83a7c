#include "host/train/compare_log.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "base/atomic_file.h"
#include "base/error.h"

namespace oanet {
namespace {

constexpr const char* kHeader =
    "step,losses,logits,gradients,gradients_median,weights,worst_gradient,worst_weight,"
    "compared_stages,tolerance";

}  // namespace

CompareLog::CompareLog(std::string path, std::int64_t resume_step) : path_(std::move(path)) {
  std::string contents = std::string(kHeader) + "\n";
  if (resume_step >= 0) {
    std::ifstream in(path_);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line))
      if (!line.empty() && std::strtoll(line.c_str(), nullptr, 10) < resume_step)
        contents += line + "\n";
  }
  write_file_atomically(path_, contents);
  out_.emplace(path_);
}

void CompareLog::append(const ComparisonResult& r, double tolerance) {
  char line[512];
  std::snprintf(line, sizeof line, "%lld,%.6e,%.6e,%.6e,%.6e,%.6e,%s,%s,%d,%.3e\n",
                static_cast<long long>(r.step), r.losses, r.logits, r.gradients,
                r.gradients_median, r.weights, r.worst_gradient.c_str(),
                r.worst_weight.c_str(), r.compared_stages, tolerance);
  out_->append(line);
}

}  // namespace oanet
