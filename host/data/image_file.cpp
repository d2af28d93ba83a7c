#include "host/data/image_file.h"

// jpeglib.h uses FILE and size_t without including their header.
// clang-format off
#include <cstdio>
#include <jpeglib.h>
#include <jerror.h>  // the JWRN_ codes, after jpeglib.h's configuration
// clang-format on
#include <png.h>
#include <sys/stat.h>

#include <cerrno>
#include <csetjmp>
#include <cstring>
#include <memory>
#include <vector>

#include "base/error.h"

namespace oanet {
namespace {

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

enum class Format { kPng, kJpeg, kOther };

Format format_of(std::FILE* file) {
  unsigned char head[8] = {};
  const std::size_t got = std::fread(head, 1, sizeof head, file);
  std::rewind(file);
  if (got == 8 && png_sig_cmp(head, 0, 8) == 0) return Format::kPng;
  if (got >= 3 && head[0] == 0xff && head[1] == 0xd8 && head[2] == 0xff) return Format::kJpeg;
  return Format::kOther;
}

// ---- PNG: libpng's errors longjmp back with the message ----

// What a check learns, kept where the library's callbacks write (in memory across the longjmp).
struct PngFailure {
  std::jmp_buf jump;
  std::string message;
  ImageSize size;
  bool too_large = false;
};

void on_png_error(png_structp png, png_const_charp message) {
  auto* failure = static_cast<PngFailure*>(png_get_error_ptr(png));
  failure->message = message;
  std::longjmp(failure->jump, 1);
}

void on_png_warning(png_structp, png_const_charp) {}  // benign (profiles, chunk order)

// The size in the IHDR chunk, which the PNG format puts first, right after the signature; zeros
// when it is not there (libpng then names the damage).
ImageSize png_header_size(std::FILE* file) {
  unsigned char head[24] = {};
  const std::size_t got = std::fread(head, 1, sizeof head, file);
  std::rewind(file);
  if (got < sizeof head || std::memcmp(head + 12, "IHDR", 4) != 0) return {};
  const auto be32 = [&](int at) {
    return std::uint64_t{head[at]} << 24 | std::uint64_t{head[at + 1]} << 16 |
           std::uint64_t{head[at + 2]} << 8 | std::uint64_t{head[at + 3]};
  };
  return {be32(16), be32(20)};
}

ImageSize check_png(std::FILE* file, std::uint64_t max_pixels, const std::string& path) {
  check_pixel_count(png_header_size(file), max_pixels, path);  // before libpng reads a chunk
  PngFailure failure;
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &failure, on_png_error, on_png_warning);
  OANET_CHECK(png, "cannot set up libpng to read '", path, "'");
  png_infop info = png_create_info_struct(png);
  std::vector<png_byte> row;  // outside the jump: destroyed normally
  if (setjmp(failure.jump) == 0) {
    png_init_io(png, file);
    png_set_user_limits(png, 0x7fffffff, 0x7fffffff);  // the pixel limit below decides
    png_read_info(png, info);
    failure.size = {png_get_image_width(png, info), png_get_image_height(png, info)};
    failure.too_large = failure.size.width * failure.size.height > max_pixels;
    if (!failure.too_large) {
      const int passes = png_set_interlace_handling(png);
      png_read_update_info(png, info);
      row.resize(png_get_rowbytes(png, info));
      for (int pass = 0; pass < passes; ++pass)
        for (std::uint64_t y = 0; y < failure.size.height; ++y)
          png_read_row(png, row.data(), nullptr);
      png_read_end(png, nullptr);
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  OANET_CHECK(failure.message.empty(), "image '", path,
              "' is corrupt or truncated (libpng: ", failure.message, "): replace the file");
  if (failure.too_large) check_pixel_count(failure.size, max_pixels, path);
  return failure.size;
}

// ---- JPEG: libjpeg's errors longjmp; its corrupt-data warnings are errors here ----

struct JpegFailure {
  jpeg_error_mgr manager;  // first: libjpeg's err pointer is this struct's address
  std::jmp_buf jump;
  std::string message;
  ImageSize size;
  bool too_large = false;
};

void on_jpeg_error(j_common_ptr jpeg) {
  auto* failure = reinterpret_cast<JpegFailure*>(jpeg->err);
  char text[JMSG_LENGTH_MAX];
  (*jpeg->err->format_message)(jpeg, text);
  failure->message = text;
  std::longjmp(failure->jump, 1);
}

// Level -1 is a warning: libjpeg met damaged data and went on (a truncated file: "Premature end
// of JPEG file", the rest of the image grey). Trace messages (levels >= 0) are ignored.
void on_jpeg_message(j_common_ptr jpeg, int level) {
  const int code = jpeg->err->msg_code;
  const bool corrupt = code == JWRN_JPEG_EOF || code == JWRN_HIT_MARKER ||
                       code == JWRN_MUST_RESYNC || code == JWRN_EXTRANEOUS_DATA ||
                       code == JWRN_HUFF_BAD_CODE || code == JWRN_ARITH_BAD_CODE ||
                       code == JWRN_NOT_SEQUENTIAL || code == JWRN_BOGUS_PROGRESSION;
  auto* failure = reinterpret_cast<JpegFailure*>(jpeg->err);
  if (level < 0 && corrupt && failure->message.empty()) {
    char text[JMSG_LENGTH_MAX];
    (*jpeg->err->format_message)(jpeg, text);
    failure->message = text;
  }
}

ImageSize check_jpeg(std::FILE* file, std::uint64_t max_pixels, const std::string& path) {
  jpeg_decompress_struct jpeg;
  JpegFailure failure;
  jpeg.err = jpeg_std_error(&failure.manager);
  failure.manager.error_exit = on_jpeg_error;
  failure.manager.emit_message = on_jpeg_message;
  std::vector<JSAMPLE> row;
  jpeg_create_decompress(&jpeg);
  if (setjmp(failure.jump) == 0) {
    jpeg_stdio_src(&jpeg, file);
    jpeg_read_header(&jpeg, TRUE);
    failure.size = {jpeg.image_width, jpeg.image_height};
    failure.too_large = failure.size.width * failure.size.height > max_pixels;
    if (!failure.too_large) {
      jpeg_start_decompress(&jpeg);
      row.resize(std::size_t{jpeg.output_width} * static_cast<std::size_t>(jpeg.output_components));
      JSAMPROW rows[1] = {row.data()};
      while (jpeg.output_scanline < jpeg.output_height && failure.message.empty())
        jpeg_read_scanlines(&jpeg, rows, 1);
      if (failure.message.empty()) jpeg_finish_decompress(&jpeg);
    }
  }
  jpeg_destroy_decompress(&jpeg);
  OANET_CHECK(failure.message.empty(), "image '", path,
              "' is corrupt or truncated (libjpeg: ", failure.message, "): replace the file");
  if (failure.too_large) check_pixel_count(failure.size, max_pixels, path);
  return failure.size;
}

}  // namespace

void check_pixel_count(const ImageSize& size, std::uint64_t max_pixels, const std::string& path) {
  OANET_CHECK(size.width * size.height <= max_pixels, "image '", path, "' is ", size.width, "x",
              size.height, " = ", size.width * size.height, " pixels, more than --max-pixels ",
              max_pixels, ": downscale the file, or raise --max-pixels if the memory allows (",
              "about 3 bytes a pixel decoded, more for SIFT)");
}

ImageSize check_image_file(const std::string& path, std::uint64_t max_pixels) {
  struct stat info {};
  const int missing = ::stat(path.c_str(), &info) == 0 ? 0 : errno;  // ENAMETOOLONG, EACCES, …
  OANET_CHECK(missing == 0, "image '", path, "' ",
              missing == ENOENT ? "does not exist" : std::strerror(missing),
              ": check the images folder and the names in the pairs file");
  OANET_CHECK(S_ISREG(info.st_mode), "image '", path,
              "' is not a regular file (a folder, device or FIFO): give the path of an image file");
  const File file(std::fopen(path.c_str(), "rb"), std::fclose);
  OANET_CHECK(file, "cannot read image '", path, "': ", std::strerror(errno));
  switch (format_of(file.get())) {
    case Format::kPng:
      return check_png(file.get(), max_pixels, path);
    case Format::kJpeg:
      return check_jpeg(file.get(), max_pixels, path);
    default:
      return {};
  }
}

}  // namespace oanet
