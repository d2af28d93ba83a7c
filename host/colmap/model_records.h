// The records of a COLMAP model as the text and binary readers hand them to
// read_reconstruction, each with where it came from ("images.txt, line 7", "points3D.bin,
// record 3"), and the checks every record gets whatever its format. Internal to host/colmap.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <string>

#include "host/colmap/reconstruction.h"

namespace oanet::colmap_files {

struct ParsedModel {
  Reconstruction model;
  std::map<std::uint32_t, std::string> image_where;
  std::map<std::uint64_t, std::string> point_where;
  std::map<std::string, std::uint32_t> image_by_name;  // COLMAP's names are unique
};

// Each checks the record (ids unique, numbers finite, the camera valid, an image's camera
// present, its quaternion not zero) and adds it; an oanet::Error names |where| and the field.
// Cameras come first, then images, then points.
void add_camera(ParsedModel& parsed, std::uint32_t id, Camera camera, const std::string& where);
// |q| is COLMAP's (qw, qx, qy, qz); normalized here, as COLMAP does.
void add_image(ParsedModel& parsed, ColmapImage image, const std::array<double, 4>& q,
               const std::array<double, 3>& t, const std::string& where);
void add_point(ParsedModel& parsed, std::uint64_t id, Point3D point, const std::string& where);

// The camera model COLMAP names |name| or numbers |id|, or an oanet::Error naming |where| and the
// supported models.
CameraModel known_model(const std::string& name, const std::string& where);
CameraModel known_model(std::int64_t id, const std::string& where);

// The three files of each format, relative to the model folder.
inline constexpr std::array<const char*, 3> kTextFiles = {"cameras.txt", "images.txt",
                                                          "points3D.txt"};
inline constexpr std::array<const char*, 3> kBinaryFiles = {"cameras.bin", "images.bin",
                                                            "points3D.bin"};

// The records of |folder|'s files in each format (references between files are checked by
// read_reconstruction).
ParsedModel read_text_model(const std::string& folder);
ParsedModel read_binary_model(const std::string& folder);

// The whole of |path|, or an oanet::Error naming it.
std::string read_whole_file(const std::string& path);

}  // namespace oanet::colmap_files
