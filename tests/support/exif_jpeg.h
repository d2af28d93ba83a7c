// JPEG files with EXIF made in the test: the tags are written by libexif (exif_data_save_data
// gives the "Exif\0\0" header and the TIFF structure), and the block goes into an APP1 segment
// right after the SOI marker of an OpenCV-encoded JPEG, where cameras put it. Suites using this
// link libexif (through oanet_match).
#pragma once
#include <libexif/exif-data.h>

#include <cstdint>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/file_bytes.h"

namespace oanet::test {

using Rational = std::pair<std::uint32_t, std::uint32_t>;  // numerator, denominator

struct ExifTags {
  std::optional<std::uint16_t> orientation;           // IFD 0
  std::optional<std::uint16_t> focal35;               // FocalLengthIn35mmFilm, mm
  std::optional<Rational> focal;                      // FocalLength, mm
  std::optional<Rational> x_resolution, y_resolution;  // FocalPlaneX/YResolution
  std::optional<std::uint16_t> resolution_unit;       // FocalPlaneResolutionUnit (2: inch)
  std::optional<std::uint32_t> pixel_x, pixel_y;      // PixelX/YDimension
};

namespace exif_detail {

inline void add(ExifData* data, ExifIfd ifd, ExifTag tag, ExifFormat format, unsigned char* value,
                unsigned int size) {
  ExifEntry* e = exif_entry_new();
  ExifMem* mem = exif_mem_new_default();
  e->tag = tag;
  e->format = format;
  e->components = 1;
  e->size = size;
  e->data = static_cast<unsigned char*>(exif_mem_alloc(mem, size));
  std::copy(value, value + size, e->data);
  exif_content_add_entry(data->ifd[ifd], e);
  exif_entry_unref(e);
  exif_mem_unref(mem);
}

inline void add_short(ExifData* d, ExifIfd ifd, ExifTag tag, std::uint16_t v) {
  unsigned char b[2];
  exif_set_short(b, exif_data_get_byte_order(d), v);
  add(d, ifd, tag, EXIF_FORMAT_SHORT, b, 2);
}

inline void add_long(ExifData* d, ExifIfd ifd, ExifTag tag, std::uint32_t v) {
  unsigned char b[4];
  exif_set_long(b, exif_data_get_byte_order(d), v);
  add(d, ifd, tag, EXIF_FORMAT_LONG, b, 4);
}

inline void add_rational(ExifData* d, ExifIfd ifd, ExifTag tag, Rational v) {
  unsigned char b[8];
  exif_set_rational(b, exif_data_get_byte_order(d), ExifRational{v.first, v.second});
  add(d, ifd, tag, EXIF_FORMAT_RATIONAL, b, 8);
}

}  // namespace exif_detail

// The APP1 payload: "Exif\0\0" then the TIFF header and IFDs, little-endian.
inline std::string exif_block(const ExifTags& tags) {
  using namespace exif_detail;
  ExifData* d = exif_data_new();
  exif_data_unset_option(d, EXIF_DATA_OPTION_FOLLOW_SPECIFICATION);
  exif_data_set_byte_order(d, EXIF_BYTE_ORDER_INTEL);
  if (tags.orientation) add_short(d, EXIF_IFD_0, EXIF_TAG_ORIENTATION, *tags.orientation);
  if (tags.focal35) add_short(d, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_LENGTH_IN_35MM_FILM, *tags.focal35);
  if (tags.focal) add_rational(d, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_LENGTH, *tags.focal);
  if (tags.x_resolution)
    add_rational(d, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_PLANE_X_RESOLUTION, *tags.x_resolution);
  if (tags.y_resolution)
    add_rational(d, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_PLANE_Y_RESOLUTION, *tags.y_resolution);
  if (tags.resolution_unit)
    add_short(d, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_PLANE_RESOLUTION_UNIT, *tags.resolution_unit);
  if (tags.pixel_x) add_long(d, EXIF_IFD_EXIF, EXIF_TAG_PIXEL_X_DIMENSION, *tags.pixel_x);
  if (tags.pixel_y) add_long(d, EXIF_IFD_EXIF, EXIF_TAG_PIXEL_Y_DIMENSION, *tags.pixel_y);
  unsigned char* bytes = nullptr;
  unsigned int size = 0;
  exif_data_save_data(d, &bytes, &size);
  exif_data_unref(d);
  if (!bytes) throw std::runtime_error("exif_data_save_data wrote nothing");
  std::string block(reinterpret_cast<const char*>(bytes), size);
  std::free(bytes);  // libexif's default allocator
  return block;
}

// |image| as a JPEG with |app1| (at most 65533 bytes) in an APP1 segment after SOI.
inline std::string jpeg_with_app1(const cv::Mat& image, const std::string& app1) {
  std::vector<unsigned char> jpeg;
  if (!cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 95}))
    throw std::runtime_error("cv::imencode failed");
  if (jpeg.size() < 2 || jpeg[0] != 0xFF || jpeg[1] != 0xD8 || app1.size() > 65533)
    throw std::runtime_error("not a JPEG, or the APP1 payload is too long");
  const std::size_t length = app1.size() + 2;  // the length field counts itself
  std::string out(reinterpret_cast<const char*>(jpeg.data()), 2);
  out += {static_cast<char>(0xFF), static_cast<char>(0xE1), static_cast<char>(length >> 8),
          static_cast<char>(length & 0xFF)};
  out += app1;
  out.append(reinterpret_cast<const char*>(jpeg.data()) + 2, jpeg.size() - 2);
  return out;
}

inline void write_jpeg_with_exif(const std::string& path, const cv::Mat& image,
                                 const ExifTags& tags) {
  write_bytes(path, jpeg_with_app1(image, exif_block(tags)));
}

}  // namespace oanet::test
