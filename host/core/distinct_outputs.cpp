#include "host/core/distinct_outputs.h"

#include <sys/stat.h>

#include "base/error.h"

namespace oanet {
namespace {

// The regular file at |path|, or none (an empty path, a missing file, a device or FIFO).
bool regular_file(const std::string& path, struct stat& info) {
  return !path.empty() && ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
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

}  // namespace oanet
