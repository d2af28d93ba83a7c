// libFuzzer: the pairs-file parser (host/data/pairs_file.h) on arbitrary text. oanet::Error is the
// expected answer to a bad file; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "base/error.h"
#include "host/data/pairs_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)oanet::parse_pairs(std::string(reinterpret_cast<const char*>(data), size), "fuzz.txt");
  } catch (const oanet::Error&) {
  }
  return 0;
}
