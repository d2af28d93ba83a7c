#include "fuzz/fuzz_input_file.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "base/atomic_file.h"
#include "base/error.h"

namespace oanet::fuzz {

std::string write_input_file(const std::uint8_t* data, std::size_t size, const char* suffix) {
  const char* dir = std::getenv("TMPDIR");
  const std::string path = std::string(dir && *dir ? dir : "/tmp") + "/oanet_fuzz_" +
                           std::to_string(getpid()) + suffix;
  // A scratch input rewritten per run, so the checked write without the rename and fsyncs of
  // write_file_atomically. A harness that cannot write its input tests nothing: stop loudly
  // rather than report clean runs.
  try {
    write_new_file(path, std::string_view(reinterpret_cast<const char*>(data), size), path);
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    std::abort();
  }
  return path;
}

}  // namespace oanet::fuzz
