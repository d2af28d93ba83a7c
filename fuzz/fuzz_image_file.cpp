// libFuzzer: an image file as `oanet match` and `oanet dump` read it (load_image: the checks of
// host/data/image_file.h, then OpenCV's decode). oanet::Error is the expected answer to a bad
// file; anything else (a crash, a sanitizer report, OpenCV's own exception) is a finding. The
// suffix does not choose the decoder: libpng, libjpeg and OpenCV look at the bytes.
#include <cstddef>
#include <cstdint>

#include "base/error.h"
#include "fuzz/fuzz_input_file.h"
#include "host/data/sift_matching.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = oanet::fuzz::write_input_file(data, size, ".img");
  try {
    (void)oanet::load_image(path, 1 << 22);  // 4 megapixels: a fuzzer's input is small
  } catch (const oanet::Error&) {
  }
  return 0;
}
