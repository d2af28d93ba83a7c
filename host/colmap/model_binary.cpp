// COLMAP's binary model (the mapper's own output; docs/colmap.md), little-endian, no padding:
//   cameras.bin   u64 count; per camera: u32 id, i32 model_id, u64 width, u64 height,
//                 f64 params[count of the model]
//   images.bin    u64 count; per image: u32 id, f64 qw qx qy qz, f64 tx ty tz, u32 camera_id,
//                 name as bytes up to a NUL, u64 points; per point: f64 x, f64 y, u64 point3D_id
//                 (2^64 − 1: none)
//   points3D.bin  u64 count; per point: u64 id, f64 x y z, u8 r g b, f64 error, u64 track length;
//                 per element: u32 image_id, u32 point2D_idx
// Every count is bounded by the bytes left in the file before anything is allocated.
#include <bit>
#include <cstring>
#include <filesystem>
#include <limits>

#include "host/colmap/model_records.h"
#include "host/core/error.h"

namespace oanet::colmap_files {
namespace {

static_assert(std::endian::native == std::endian::little,
              "COLMAP's binary files are little-endian");

// The smallest size of one record of each kind, for bounding the counts.
constexpr std::uint64_t kMinCameraBytes = 4 + 4 + 8 + 8 + 3 * 8;
constexpr std::uint64_t kMinImageBytes = 4 + 4 * 8 + 3 * 8 + 4 + 1 + 8;
constexpr std::uint64_t kPoint2DBytes = 8 + 8 + 8;
constexpr std::uint64_t kMinPointBytes = 8 + 3 * 8 + 3 + 8 + 8;
constexpr std::uint64_t kTrackElementBytes = 4 + 4;
constexpr std::size_t kMaxNameBytes = 4096;

// Reads fields of |path|'s bytes in order; a read past the end names the file, the record and
// the field ("truncated").
class ByteReader {
 public:
  explicit ByteReader(std::string path) : path_(std::move(path)), bytes_(read_whole_file(path_)) {}

  void set_record(std::string record) { record_ = std::move(record); }
  std::string where() const { return path_ + ", " + record_; }
  std::uint64_t left() const { return bytes_.size() - offset_; }

  template <class T>
  T read(const char* field) {
    OANET_CHECK(left() >= sizeof(T), where(), ": field ", field, " at byte ", offset_,
                ": the file ends there (truncated: ", bytes_.size(), " bytes); re-export it");
    T v;
    std::memcpy(&v, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return v;
  }

  // A count of records of at least |min_bytes| each, checked against the bytes left.
  std::uint64_t read_count(const char* field, std::uint64_t min_bytes) {
    const auto n = read<std::uint64_t>(field);
    OANET_CHECK(n <= left() / min_bytes, where(), ": field ", field, " says ", n,
                " records of at least ", min_bytes, " bytes, but only ", left(),
                " bytes are left (a corrupt or truncated file)");
    return n;
  }

  std::string read_name(const char* field) {
    const void* nul = std::memchr(bytes_.data() + offset_, '\0',
                                  std::min<std::uint64_t>(left(), kMaxNameBytes + 1));
    OANET_CHECK(nul != nullptr, where(), ": field ", field, " at byte ", offset_,
                ": no NUL-terminated name of at most ", kMaxNameBytes, " bytes (truncated?)");
    const auto length =
        static_cast<std::size_t>(static_cast<const char*>(nul) - (bytes_.data() + offset_));
    std::string name(bytes_.data() + offset_, length);
    offset_ += length + 1;
    return name;
  }

  void expect_end() const {
    OANET_CHECK(left() == 0, path_, ": ", left(),
                " bytes after the last record (not a COLMAP binary model file?)");
  }

 private:
  std::string path_;
  std::string bytes_;
  std::uint64_t offset_ = 0;
  std::string record_ = "header";
};

void read_cameras(const std::string& path, ParsedModel& parsed) {
  ByteReader in(path);
  const std::uint64_t n = in.read_count("num_cameras", kMinCameraBytes);
  for (std::uint64_t i = 0; i < n; ++i) {
    in.set_record("record " + std::to_string(i));
    const auto id = in.read<std::uint32_t>("camera_id");
    in.set_record("record " + std::to_string(i) + " (camera " + std::to_string(id) + ")");
    Camera c;
    c.model = known_model(in.read<std::int32_t>("model_id"), in.where());
    const std::uint64_t width = in.read<std::uint64_t>("width");
    const std::uint64_t height = in.read<std::uint64_t>("height");
    constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    OANET_CHECK(width <= kMax && height <= kMax, in.where(), ": field width/height: ", width, "x",
                height, " is not an image size");
    c.width = static_cast<std::int64_t>(width);
    c.height = static_cast<std::int64_t>(height);
    for (int k = 0; k < camera_param_count(c.model); ++k)
      c.params.push_back(in.read<double>("params"));
    add_camera(parsed, id, std::move(c), in.where());
  }
  in.expect_end();
}

void read_images(const std::string& path, ParsedModel& parsed) {
  ByteReader in(path);
  const std::uint64_t n = in.read_count("num_reg_images", kMinImageBytes);
  for (std::uint64_t i = 0; i < n; ++i) {
    in.set_record("record " + std::to_string(i));
    ColmapImage image;
    image.id = in.read<std::uint32_t>("image_id");
    in.set_record("record " + std::to_string(i) + " (image " + std::to_string(image.id) + ")");
    std::array<double, 4> q{};
    for (double& v : q) v = in.read<double>("qvec");
    std::array<double, 3> t{};
    for (double& v : t) v = in.read<double>("tvec");
    image.camera_id = in.read<std::uint32_t>("camera_id");
    image.name = in.read_name("name");
    const std::uint64_t points = in.read_count("num_points2D", kPoint2DBytes);
    image.points2D.reserve(points);
    image.point3D_ids.reserve(points);
    for (std::uint64_t k = 0; k < points; ++k) {
      const double x = in.read<double>("points2D x");
      const double y = in.read<double>("points2D y");
      image.points2D.emplace_back(colmap_to_project_pixel(x), colmap_to_project_pixel(y));
      const auto id = in.read<std::uint64_t>("point3D_id");
      if (id == std::numeric_limits<std::uint64_t>::max()) {
        image.point3D_ids.push_back(kNoPoint3D);
      } else {
        OANET_CHECK(id <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()),
                    in.where(), ": field point3D_id of point ", k, ": ", id, " is out of range");
        image.point3D_ids.push_back(static_cast<std::int64_t>(id));
      }
    }
    add_image(parsed, std::move(image), q, t, in.where());
  }
  in.expect_end();
}

void read_points(const std::string& path, ParsedModel& parsed) {
  ByteReader in(path);
  const std::uint64_t n = in.read_count("num_points3D", kMinPointBytes);
  for (std::uint64_t i = 0; i < n; ++i) {
    in.set_record("record " + std::to_string(i));
    const auto id = in.read<std::uint64_t>("point3D_id");
    in.set_record("record " + std::to_string(i) + " (point3D " + std::to_string(id) + ")");
    OANET_CHECK(id <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()),
                in.where(), ": field point3D_id: ", id, " is out of range");
    Point3D point;
    for (int k = 0; k < 3; ++k) point.xyz[k] = in.read<double>("xyz");
    for (int k = 0; k < 3; ++k) in.read<std::uint8_t>("rgb");
    point.error = in.read<double>("error");
    const std::uint64_t length = in.read_count("track_length", kTrackElementBytes);
    point.track.reserve(length);
    for (std::uint64_t k = 0; k < length; ++k) {
      const auto image_id = in.read<std::uint32_t>("track image_id");
      point.track.push_back({image_id, in.read<std::uint32_t>("track point2D_idx")});
    }
    add_point(parsed, id, std::move(point), in.where());
  }
  in.expect_end();
}

}  // namespace

ParsedModel read_binary_model(const std::string& folder) {
  const std::filesystem::path dir(folder);
  ParsedModel parsed;
  read_cameras((dir / kBinaryFiles[0]).string(), parsed);
  read_images((dir / kBinaryFiles[1]).string(), parsed);
  read_points((dir / kBinaryFiles[2]).string(), parsed);
  return parsed;
}

}  // namespace oanet::colmap_files
