// A COLMAP sparse model (the mapper's output folder, e.g. sparse/0): cameras, registered images
// with their poses and 2-D points, and 3-D points with their tracks, read from the text files
// (cameras.txt, images.txt, points3D.txt) or the binary ones (.bin), whichever the folder holds.
// Formats: docs/colmap.md. Every record is checked (numbers finite, counts bounded by the file
// before anything is allocated, every reference resolved); errors name the file, the record (line
// or record index) and the field.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "host/colmap/camera_model.h"

namespace oanet {

// COLMAP's "no 3-D point" for a 2-D point (-1 in the text files, the largest uint64 in binary).
inline constexpr std::int64_t kNoPoint3D = -1;

struct ColmapImage {
  std::uint32_t id = 0;
  std::string name;  // relative to the images folder
  std::uint32_t camera_id = 0;
  // World to camera, X_cam = R·X_world + t, in COLMAP's (= OpenCV's) camera frame: x right,
  // y down, z forward. R from COLMAP's unit Hamilton quaternion (qw, qx, qy, qz).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> points2D;  // keypoints in the project's pixels (converted)
  std::vector<std::int64_t> point3D_ids;  // one per 2-D point; kNoPoint3D where none
};

struct TrackElement {
  std::uint32_t image_id = 0;
  std::uint32_t point2D_index = 0;
};

struct Point3D {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  double error = 0;  // mean reprojection error, pixels (as COLMAP stores it)
  std::vector<TrackElement> track;
};

struct Reconstruction {
  std::map<std::uint32_t, Camera> cameras;      // by COLMAP's camera id
  std::map<std::uint32_t, ColmapImage> images;  // by image id: iteration order is the id order
  std::map<std::uint64_t, Point3D> points;      // by point3D id
  std::string source;  // the folder and format, e.g. "sparse/0 (binary)", for messages
};

// Reads the model in |folder|: the three .bin files if all are there, else the three .txt files.
// Throws oanet::Error naming the folder when neither set is complete (and which files are
// missing), and naming the file, record and field for any bad record: an unknown camera model,
// a wrong parameter count, NaN or inf, a truncated binary file, a count larger than the file can
// hold, a duplicate id, an image whose camera is absent, a 2-D point whose 3-D point is absent, a
// track element whose image or 2-D point is absent or does not point back.
Reconstruction read_reconstruction(const std::string& folder);

// The camera of |image| in |model| (present: read_reconstruction checked it).
const Camera& camera_of(const Reconstruction& model, const ColmapImage& image);

// The relative pose T_0to1 = T_1 · T_0⁻¹ (X1 = R·X0 + t), the pairs files' convention.
struct RelativePose {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};
RelativePose relative_pose(const ColmapImage& image0, const ColmapImage& image1);

}  // namespace oanet
