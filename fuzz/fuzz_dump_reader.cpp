// libFuzzer: the dump reader (host/data/dump_file.h) through Dataset, the way train and eval read
// a dump: every pair, filtered with side channels and virtual points. oanet::Error is the
// expected answer to a bad file; anything else (a crash, a sanitizer report, another exception)
// is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_input_file.h"
#include "base/error.h"
#include "host/data/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = oanet::fuzz::write_input_file(data, size, ".h5");
  try {
    oanet::Dataset dataset(path, oanet::DataOptions{2, 2, 0.8});
    for (std::int64_t i = 0; i < dataset.size() && i < 16; ++i) (void)dataset.pair(i);
  } catch (const oanet::Error&) {
  }
  return 0;
}
