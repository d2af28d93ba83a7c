// libFuzzer: the checkpoint reader (host/core/checkpoint.h) as train --resume and eval use it.
// oanet::Error is the expected answer to a bad file; anything else is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_input_file.h"
#include "host/core/checkpoint.h"
#include "base/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = oanet::fuzz::write_input_file(data, size, ".h5");
  try {
    (void)oanet::load_checkpoint(path);
  } catch (const oanet::Error&) {
  }
  return 0;
}
