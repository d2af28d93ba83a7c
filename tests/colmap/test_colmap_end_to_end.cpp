// Issue 26's end-to-end comparison, small: five views of ../shared's bundler_kermit (640x480,
// poses from Bundler) through COLMAP's SIFT and exhaustive matching, then the mapper on (a)
// COLMAP's own verification, (b) `oanet colmap-verify` with the shipped model, (c) (b) with
// --ransac. Registered images, mean reprojection error, the relative-pose errors over the
// registered pairs against the ground truth (relative poses need no similarity alignment) and
// the wall times are printed; the target is checked: (b) or (c) registers at least as
// many images as (a), with pose errors no worse. Skipped without ../shared or `colmap`.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "host/eval/pose_error.h"
#include "tests/colmap/colmap_scene.h"
#include "tests/support/cli_run.h"
#include "tests/support/temp_path.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kImages = {"kermit000.jpg", "kermit001.jpg", "kermit002.jpg",
                                          "kermit003.jpg", "kermit005.jpg"};

// poses.txt: name fx fy cx cy qw qx qy qz tx ty tz (world to camera), as the images of a model.
std::map<std::string, ColmapImage> read_ground_truth(const std::string& path) {
  std::map<std::string, ColmapImage> poses;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    std::string name;
    double fx, fy, cx, cy;
    std::array<double, 4> q;
    ColmapImage p;
    if (f >> name >> fx >> fy >> cx >> cy >> q[0] >> q[1] >> q[2] >> q[3] >> p.t[0] >> p.t[1] >>
        p.t[2]) {
      p.R = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>(rotation_from_quaternion(q).data());
      poses[name] = p;
    }
  }
  return poses;
}

// Row-major R and t of X1 = R X0 + t between two images.
void relative(const ColmapImage& a, const ColmapImage& b, std::array<double, 9>& R,
              std::array<double, 3>& t) {
  const RelativePose p = relative_pose(a, b);
  for (int k = 0; k < 9; ++k) R[static_cast<std::size_t>(k)] = p.R(k / 3, k % 3);
  t = {p.t.x(), p.t.y(), p.t.z()};
}

struct PoseErrors {
  double median_rotation = 0, worst_rotation = 0, median_translation = 0;  // degrees
  int pairs = 0;
};

PoseErrors pose_errors(const MapperResult& m, const std::map<std::string, ColmapImage>& gt) {
  std::map<std::string, ColmapImage> registered;
  for (const auto& [id, image] : m.model.images) registered[image.name] = image;
  std::vector<double> rotation, translation;
  for (std::size_t i = 0; i < kImages.size(); ++i)
    for (std::size_t j = i + 1; j < kImages.size(); ++j) {
      if (!registered.count(kImages[i]) || !registered.count(kImages[j])) continue;
      std::array<double, 9> R_gt, R;
      std::array<double, 3> t_gt, t;
      relative(gt.at(kImages[i]), gt.at(kImages[j]), R_gt, t_gt);
      relative(registered.at(kImages[i]), registered.at(kImages[j]), R, t);
      const PoseError e = pose_error(R_gt, t_gt, R, t);
      rotation.push_back(e.rotation * 180 / std::numbers::pi);
      translation.push_back(e.translation * 180 / std::numbers::pi);
    }
  PoseErrors out;
  out.pairs = static_cast<int>(rotation.size());
  if (rotation.empty()) return out;
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  out.median_rotation = median(rotation);
  out.worst_rotation = *std::max_element(rotation.begin(), rotation.end());
  out.median_translation = median(translation);
  return out;
}

TEST(ColmapEndToEnd, KermitRegistersAtLeastAsManyImagesAsColmapsVerification) {
  const std::string scene = std::string(OANET_SHARED_DIR) + "/data/photos/bundler_kermit";
  if (!fs::exists(scene + "/poses.txt")) GTEST_SKIP() << "../shared/data not present";
  if (!colmap_on_path()) GTEST_SKIP() << "colmap is not on PATH";
  const TempPath dir("");
  const std::string images = dir.str() + "/images";
  fs::create_directories(images);
  for (const std::string& name : kImages)
    fs::copy_file(scene + "/images/" + name, images + "/" + name);
  const std::string a = dir.str() + "/a.db";
  ASSERT_TRUE(colmap_features_and_matches(a, images, nullptr, 2000));
  const std::map<std::string, ColmapImage> gt = read_ground_truth(scene + "/poses.txt");

  struct Variant {
    const char* name;
    std::string flags;  // of oanet colmap-verify; empty: COLMAP's own verification
  };
  const std::vector<Variant> variants = {{"(a) COLMAP's verification", ""},
                                         {"(b) colmap-verify", "--overwrite"},
                                         {"(c) colmap-verify --ransac", "--overwrite --ransac"}};
  std::vector<MapperResult> results;
  std::vector<PoseErrors> errors;
  std::printf(
      "| variant | registered | reprojection (px) | rot. median / worst (deg) | "
      "transl. median (deg) | verify (s) | mapper (s) |\n|---|---|---|---|---|---|---|\n");
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const std::string db = dir.str() + "/" + std::to_string(v) + ".db";
    fs::copy_file(a, db);
    double verify_seconds = 0;
    if (!variants[v].flags.empty()) {
      const auto start = std::chrono::steady_clock::now();
      const CliResult r = run_cli("colmap-verify --database " + db + " --image_path " + images +
                                  " --device cpu --threads 2 " + variants[v].flags);
      verify_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    // A mapper that finds no initial pair fails: that variant registers nothing.
    results.push_back(run_mapper(db, images, dir.str() + "/sparse" + std::to_string(v)));
    const PoseErrors e = pose_errors(results.back(), gt);
    errors.push_back(e);
    std::printf("| %s | %d | %.3f | %.2f / %.2f | %.2f | %.1f | %.1f |\n", variants[v].name,
                results.back().registered, results.back().reprojection_error, e.median_rotation,
                e.worst_rotation, e.median_translation, verify_seconds, results.back().seconds);
  }
  // The target for (b) or (c): as many images registered, pose errors no worse, within
  // what repeated runs of COLMAP itself vary by here (its threads make each run's features and
  // RANSAC differ: medians 0.6-0.7 deg against Bundler's poses).
  bool met = false;
  for (std::size_t v = 1; v < results.size(); ++v)
    met = met || (results[v].registered >= results[0].registered &&
                  errors[v].median_rotation <= errors[0].median_rotation + 0.5);
  EXPECT_TRUE(met) << "neither (b) nor (c) registers as many images as (a) as accurately";
}

}  // namespace
}  // namespace oanet::test
