// An image file checked before it is decoded. It must be a regular file (a FIFO would block,
// /dev/zero never end). PNG and JPEG, the formats of every data set here, are read by libpng and
// libjpeg first: the size in the header against a pixel limit (a 12000² PNG is 432 MB decoded,
// before SIFT's pyramid), then every row decoded into one row's buffer, so that a truncated or
// corrupt file is an error naming it (libpng's errors; libjpeg's corrupt-data warnings, which
// OpenCV only prints: a truncated JPEG decoded partly gave a confident pose of 117°). Other
// formats are left to OpenCV, their size checked once decoded. Cost: docs/reliability.md.
#pragma once
#include <cstdint>
#include <string>

namespace oanet {

// The default of --max-pixels: 100 megapixels, about 300 MB decoded.
inline constexpr std::uint64_t kDefaultMaxPixels = 100'000'000;

struct ImageSize {
  std::uint64_t width = 0, height = 0;
};

// Throws oanet::Error naming |path| when it is missing or not a regular file, or, for PNG and
// JPEG, when its header declares more than |max_pixels| pixels or a row does not decode. Returns
// the size from the header, or zeros for another format.
ImageSize check_image_file(const std::string& path, std::uint64_t max_pixels);

// Throws unless |size| (of |path|) holds at most |max_pixels| pixels.
void check_pixel_count(const ImageSize& size, std::uint64_t max_pixels, const std::string& path);

}  // namespace oanet
