#include "host/core/distinct_outputs.h"

#include <sys/stat.h>

#include <filesystem>

#include "base/error.h"

namespace oanet {
namespace {

// The regular file at |path|, or none (an empty path, a missing file, a device or FIFO).
bool regular_file(const std::string& path, struct stat& info) {
  return !path.empty() && ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

// |a| and |b| name one file, whether it exists yet or not.
bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0)
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  std::error_code error;
  const std::filesystem::path ca = std::filesystem::weakly_canonical(a, error);
  if (error) return false;
  const std::filesystem::path cb = std::filesystem::weakly_canonical(b, error);
  return !error && ca == cb;
}

}  // namespace

void check_outputs_are_not_inputs(const std::vector<NamedPath>& outputs,
                                  const std::vector<NamedPath>& inputs) {
  for (const auto& [output_name, output] : outputs) {
    struct stat out {};
    if (!regular_file(output, out)) continue;
    for (const auto& [input_name, input] : inputs) {
      struct stat in {};
      OANET_CHECK(!regular_file(input, in) || in.st_dev != out.st_dev || in.st_ino != out.st_ino,
                  output_name, " '", output, "' is the same file as ", input_name, " '", input,
                  "': writing it would destroy the input; name another file for ", output_name);
    }
  }
}

void check_outputs_are_distinct(const std::vector<NamedPath>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i)
    for (std::size_t j = i + 1; j < outputs.size(); ++j) {
      const auto& [first_name, first] = outputs[i];
      const auto& [second_name, second] = outputs[j];
      OANET_CHECK(first.empty() || second.empty() || !same_file(first, second), first_name, " '",
                  first, "' and ", second_name, " '", second,
                  "' are one file: the second would replace the first; give them different names");
    }
}

}  // namespace oanet
