// libFuzzer: the parity-fixture reader (host/reference/parity.h) as check-parity uses it.
// oanet::Error is the expected answer to a bad file; anything else is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_input_file.h"
#include "base/error.h"
#include "host/reference/parity.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = oanet::fuzz::write_input_file(data, size, ".h5");
  try {
    (void)oanet::reference::ParityFixture::load(path);
  } catch (const oanet::Error&) {
  }
  return 0;
}
