// Real COLMAP databases for the tests: a small scene rendered in the test (textured boxes in a
// room corner, seen by a row of cameras with known K and poses), and Debian's `colmap` run on it
// on the CPU (feature_extractor, exhaustive_matcher, mapper). Tests that need `colmap` skip
// without it on PATH.
#pragma once
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "host/colmap/reconstruction.h"
#include "tests/support/cli_run.h"
#include "tests/support/synthetic_views.h"

namespace oanet::test {

inline bool colmap_on_path() {
  return run_shell("command -v colmap > /dev/null 2>&1").exit_code == 0;
}

// `colmap <arguments>` at low priority with its log in |log|; true when it exited 0.
inline bool run_colmap(const std::string& arguments, const std::string& log) {
  return run_shell("nice -n 10 colmap " + arguments + " > '" + log + "' 2>&1").exit_code == 0;
}

struct RenderedScene {
  int width = 0, height = 0;
  double f = 0, cx = 0, cy = 0;  // project pixels (pixel centres at integers), every camera
  std::vector<std::string> names;
  std::vector<std::array<double, 9>> R;  // world to camera, row-major: X_cam = R X + t
  std::vector<std::array<double, 3>> t;
};

// A textured rectangle: corner + s·a + r·b for s in [0, width], r in [0, height] (world units).
struct TexturedPlane {
  cv::Vec3d corner, a, b;
  double width, height;
  cv::Mat texture;
};

// |count| views (PNG, no EXIF) of |width|×|height| pixels into |folder|: cameras on a line 2
// units long, 5 units from the back wall, each turned to look at the scene's centre.
inline RenderedScene render_scene(const std::string& folder, int count, int width, int height) {
  constexpr double kTexels = 110;  // texture pixels per world unit
  const auto plane = [&](cv::Vec3d corner, cv::Vec3d a, cv::Vec3d b, double w, double h,
                         std::uint64_t seed) {
    return TexturedPlane{
        corner, a,
        b,      w,
        h,      random_texture(static_cast<int>(w * kTexels), static_cast<int>(h * kTexels), seed)};
  };
  const std::vector<TexturedPlane> planes = {
      plane({-5, -4, 7}, {1, 0, 0}, {0, 1, 0}, 10, 6, 11),           // back wall
      plane({-5, 2, 1.5}, {1, 0, 0}, {0, 0, 1}, 10, 5.5, 12),        // floor
      plane({-2.6, -0.6, 4.4}, {1, 0, 0}, {0, 1, 0}, 2, 2.6, 13),    // box 1, front
      plane({-0.6, -0.6, 4.4}, {0, 0, 1}, {0, 1, 0}, 1.6, 2.6, 14),  // box 1, side
      plane({0.9, -1.6, 5.4}, {1, 0, 0}, {0, 1, 0}, 1.8, 3.6, 15),   // box 2, front
  };
  RenderedScene s;
  s.width = width;
  s.height = height;
  s.f = 0.85 * width;
  s.cx = (width - 1) / 2.0;
  s.cy = (height - 1) / 2.0;
  std::filesystem::create_directories(folder);
  const cv::Vec3d target(0, 0.3, 6);
  for (int k = 0; k < count; ++k) {
    const cv::Vec3d C(-1.0 + 2.0 * k / std::max(1, count - 1), -0.4, 0);
    const cv::Vec3d z = cv::normalize(target - C);
    const cv::Vec3d x = cv::normalize(cv::Vec3d(0, 1, 0).cross(z));  // y is down
    const cv::Vec3d y = z.cross(x);
    const cv::Matx33d R(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
    const cv::Vec3d t = -(R * C);
    cv::Mat depth(height, width, CV_64F, cv::Scalar(std::numeric_limits<double>::infinity()));
    cv::Mat image(height, width, CV_8UC3, cv::Scalar(90, 90, 90));
    for (const TexturedPlane& p : planes) {
      const cv::Vec3d n = p.a.cross(p.b);
      cv::Mat map_x(height, width, CV_32F, cv::Scalar(-1)),
          map_y(height, width, CV_32F, cv::Scalar(-1));
      cv::Mat hit(height, width, CV_8U, cv::Scalar(0));
      for (int v = 0; v < height; ++v)
        for (int u = 0; u < width; ++u) {
          const cv::Vec3d d = R.t() * cv::Vec3d((u - s.cx) / s.f, (v - s.cy) / s.f, 1);
          const double along = n.dot(d);
          if (std::abs(along) < 1e-12) continue;
          const double depth_along = n.dot(p.corner - C) / along;  // the ray's z in the camera
          if (depth_along <= 0 || depth_along >= depth.at<double>(v, u)) continue;
          const cv::Vec3d X = C + depth_along * d - p.corner;
          const double sa = X.dot(p.a), sb = X.dot(p.b);
          if (sa < 0 || sb < 0 || sa > p.width || sb > p.height) continue;
          depth.at<double>(v, u) = depth_along;
          map_x.at<float>(v, u) = static_cast<float>(sa * kTexels);
          map_y.at<float>(v, u) = static_cast<float>(sb * kTexels);
          hit.at<std::uint8_t>(v, u) = 1;
        }
      cv::Mat sampled;
      cv::remap(p.texture, sampled, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT);
      sampled.copyTo(image, hit);
    }
    const std::string name = "view" + std::to_string(k) + ".png";
    EXPECT_TRUE(cv::imwrite(folder + "/" + name, image));
    s.names.push_back(name);
    std::array<double, 9> r{};
    for (int i = 0; i < 9; ++i) r[static_cast<std::size_t>(i)] = R.val[i];
    s.R.push_back(r);
    s.t.push_back({t[0], t[1], t[2]});
  }
  return s;
}

// COLMAP's feature extraction (at most |features| per image) and exhaustive matching into a new
// |database|; with |known_focal| one PINHOLE camera of the scene's intrinsics (a focal prior),
// without it SIMPLE_RADIAL cameras, COLMAP's own guess per image unless |extraction_options|
// (more feature_extractor options) set them. Logs next to the database.
inline bool colmap_features_and_matches(const std::string& database, const std::string& images,
                                        const RenderedScene* known_focal, int features,
                                        const std::string& extraction_options = "") {
  std::string camera = "--ImageReader.camera_model SIMPLE_RADIAL";
  if (known_focal) {
    // COLMAP's principal point is half a pixel larger (camera_model.h).
    const RenderedScene& s = *known_focal;
    camera =
        "--ImageReader.camera_model PINHOLE --ImageReader.single_camera 1 "
        "--ImageReader.camera_params " +
        std::to_string(s.f) + "," + std::to_string(s.f) + "," + std::to_string(s.cx + 0.5) + "," +
        std::to_string(s.cy + 0.5);
  }
  return run_colmap("feature_extractor --database_path '" + database + "' --image_path '" + images +
                        "' " + camera +
                        " --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads 2 "
                        "--SiftExtraction.max_num_features " +
                        std::to_string(features) + " " + extraction_options,
                    database + ".features.log") &&
         run_colmap("exhaustive_matcher --database_path '" + database +
                        "' --SiftMatching.use_gpu 0 --SiftMatching.num_threads 2",
                    database + ".matches.log");
}

// R(q) of a Hamilton quaternion (w, x, y, z), row-major (COLMAP's qvec and images.txt).
inline std::array<double, 9> rotation_from_quaternion(const std::array<double, 4>& q) {
  const double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {(w * w + x * x - y * y - z * z) / n,
          2 * (x * y - w * z) / n,
          2 * (x * z + w * y) / n,
          2 * (x * y + w * z) / n,
          (w * w - x * x + y * y - z * z) / n,
          2 * (y * z - w * x) / n,
          2 * (x * z - w * y) / n,
          2 * (y * z + w * x) / n,
          (w * w - x * x - y * y + z * z) / n};
}

// What `colmap mapper` made of a database: its model with the most images, as model_analyzer
// counts it, and the model itself (host/colmap/reconstruction.h).
struct MapperResult {
  int registered = 0;             // 0 also when the mapper failed (no initial pair)
  double reprojection_error = 0;  // px, mean
  double seconds = 0;
  Reconstruction model;
};

// Runs the mapper into |output| (a new folder) and reads the model with the most images.
inline MapperResult run_mapper(const std::string& database, const std::string& images,
                               const std::string& output) {
  MapperResult r;
  std::filesystem::create_directories(output);
  const auto start = std::chrono::steady_clock::now();
  if (!run_colmap("mapper --database_path '" + database + "' --image_path '" + images +
                      "' --output_path '" + output + "' --Mapper.num_threads 2",
                  output + "/mapper.log"))
    return r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const auto& entry : std::filesystem::directory_iterator(output)) {
    if (!entry.is_directory()) continue;
    const std::string model = entry.path().string();
    const std::string log = model + ".analysis";
    if (!run_colmap("model_analyzer --path '" + model + "'", log)) continue;
    std::ifstream in(log);
    int registered = 0;
    double error = 0;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("Registered images: ", 0) == 0) registered = std::stoi(line.substr(19));
      if (line.rfind("Mean reprojection error: ", 0) == 0) error = std::stod(line.substr(25));
    }
    if (registered <= r.registered) continue;
    r.registered = registered;
    r.reprojection_error = error;
    r.model = read_reconstruction(model);
  }
  return r;
}

}  // namespace oanet::test
