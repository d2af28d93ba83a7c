// COLMAP's camera models, the five its feature extractor and mapper use by default, with the
// parameters exactly as COLMAP stores them (cameras.txt/.bin, the database's `cameras` table),
// and the one conversion between COLMAP's pixel convention and this project's.
//
// Pixel conventions: COLMAP puts the centre of the upper-left pixel at (0.5, 0.5), so its
// principal points (cx = width/2 by default) and its keypoints (points2D, the database's
// `keypoints`) are half a pixel larger than in OpenCV's convention, which the pairs files, the
// dumps and every keypoint of this project use (pixel centres at integers, the upper-left one at
// (0, 0); ../shared/data/README.md). colmap_to_project_pixel / project_to_colmap_pixel are the only
// place that converts; every function below that takes or returns pixels uses the project's.
//
// Distortion acts on normalized coordinates (u, v) = (X/Z, Y/Z) as COLMAP and OpenCV define it:
//   r² = u² + v², radial = k1 r² + k2 r⁴,
//   u_d = u (1 + radial) + 2 p1 u v + p2 (r² + 2u²),
//   v_d = v (1 + radial) + 2 p2 u v + p1 (r² + 2v²),
// then pixel = (fx u_d + cx, fy v_d + cy). SIMPLE_RADIAL has k1 = k only, RADIAL k1 and k2.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace oanet {

// The values are COLMAP's model ids (camera_models.h: the `model` column and the binary field).
enum class CameraModel : int {
  kSimplePinhole = 0,  // f, cx, cy
  kPinhole = 1,        // fx, fy, cx, cy
  kSimpleRadial = 2,   // f, cx, cy, k
  kRadial = 3,         // f, cx, cy, k1, k2
  kOpenCV = 4,         // fx, fy, cx, cy, k1, k2, p1, p2
};

// COLMAP's name of |model| ("SIMPLE_PINHOLE", …) and its id.
const char* camera_model_name(CameraModel model);
inline int camera_model_id(CameraModel model) { return static_cast<int>(model); }
// The model COLMAP calls |name| (exact, upper case) or has id |id|; nullopt for any other
// (COLMAP's fisheye, FOV and full-OpenCV models are not supported).
std::optional<CameraModel> camera_model_from_name(std::string_view name);
std::optional<CameraModel> camera_model_from_id(std::int64_t id);
// "SIMPLE_PINHOLE (0), PINHOLE (1), …": for errors that name what is supported.
std::string supported_camera_models();
// How many parameters COLMAP stores for |model|.
int camera_param_count(CameraModel model);
// COLMAP's names of |model|'s parameters in order ("fx, fy, cx, cy, …"), for errors and docs.
const char* camera_param_names(CameraModel model);

// The pixel convention conversion (see the header comment): one coordinate, x or y.
inline constexpr double kColmapPixelOffset = 0.5;
inline double colmap_to_project_pixel(double c) { return c - kColmapPixelOffset; }
inline double project_to_colmap_pixel(double c) { return c + kColmapPixelOffset; }

struct Camera {
  CameraModel model = CameraModel::kPinhole;
  std::int64_t width = 0, height = 0;  // pixels
  std::vector<double> params;          // as COLMAP stores them (principal point in its pixels)
};

// Empty when |camera| is usable: camera_param_count(model) parameters, all finite, focal lengths
// > 0, a positive size; otherwise why not ("has 3 parameters, PINHOLE needs 4 (fx, fy, cx, cy)").
std::string why_not_a_camera(const Camera& camera);

// The pinhole part in the project's pixels: [fx 0 cx; 0 fy cy; 0 0 1], row-major, with the
// principal point converted from COLMAP's. The matrix the pairs files and dumps store.
std::array<double, 9> intrinsics_matrix(const Camera& camera);

// Whether any distortion parameter is non-zero (a pinhole model never has any).
bool has_distortion(const Camera& camera);

// Normalized coordinates (z = 1) under the camera's distortion, and back. Undistortion inverts
// the distortion by Newton's method from the distorted point; it throws oanet::Error when that
// does not converge (a point beyond where the distortion polynomial is invertible: the camera's
// parameters are wrong for it).
Eigen::Vector2d distort_normalized(const Camera& camera, const Eigen::Vector2d& undistorted);
Eigen::Vector2d undistort_normalized(const Camera& camera, const Eigen::Vector2d& distorted);

// A keypoint in the project's pixels, as the camera saw it, to where a distortion-free camera
// with intrinsics_matrix(camera) would have seen it (project pixels), and back. Normalizing the
// undistorted pixel by intrinsics_matrix(camera) gives the true normalized coordinates.
Eigen::Vector2d undistort_pixel(const Camera& camera, const Eigen::Vector2d& pixel);
Eigen::Vector2d distort_pixel(const Camera& camera, const Eigen::Vector2d& pixel);

}  // namespace oanet
