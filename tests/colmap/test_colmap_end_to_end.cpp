// Issue 26's end-to-end comparison, small: COLMAP's SIFT and exhaustive matching, then the
// mapper on (a) COLMAP's own verification, (b) `oanet colmap-verify` with the shipped model, (c)
// (b) with --ransac, on five views of ../shared's bundler_kermit (640x480, poses from Bundler)
// and on strecha_entry_p10 (LiDAR-registered GT) at low resolution. Registered images, mean
// reprojection error, the relative-pose errors over the registered pairs against the ground
// truth (relative poses need no similarity alignment) and the wall times are printed; the
// issue's target is checked: (b) or (c) registers at least as many images as (a), with pose
// errors no worse. Skipped without ../shared or `colmap`.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "host/colmap/camera_model.h"
#include "host/colmap/colmap_database.h"
#include "host/colmap/pose_comparison.h"
#include "host/data/pairs_file.h"
#include "host/eval/pose_error.h"
#include "tests/colmap/colmap_scene.h"
#include "tests/support/cli_run.h"
#include "tests/support/compare.h"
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

struct Variant {
  const char* name;
  std::string flags;  // of oanet colmap-verify; empty: COLMAP's own verification
};
const std::vector<Variant> kVariants = {{"(a) COLMAP's verification", ""},
                                        {"(b) colmap-verify", "--overwrite"},
                                        {"(c) colmap-verify --ransac", "--overwrite --ransac"}};

struct VariantRun {
  MapperResult mapper;
  double verify_seconds = 0;
};

// A copy of the |matched| database in |dir|, verified by variant |v| and mapped.
VariantRun run_variant(const std::string& matched, const std::string& images,
                       const std::string& dir, std::size_t v) {
  const std::string db = dir + "/" + std::to_string(v) + ".db";
  fs::copy_file(matched, db);
  VariantRun run;
  if (!kVariants[v].flags.empty()) {
    const auto start = std::chrono::steady_clock::now();
    const CliResult r = run_cli("colmap-verify --database " + db + " --image_path " + images +
                                " --device cpu --threads 2 " + kVariants[v].flags);
    run.verify_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r.exit_code != 0) {
      ADD_FAILURE() << r.output;
      return run;
    }
  }
  // A mapper that finds no initial pair fails: that variant registers nothing.
  run.mapper = run_mapper(db, images, dir + "/sparse" + std::to_string(v));
  return run;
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

  std::vector<MapperResult> results;
  std::vector<PoseErrors> errors;
  std::printf(
      "| variant | registered | reprojection (px) | rot. median / worst (deg) | "
      "transl. median (deg) | verify (s) | mapper (s) |\n|---|---|---|---|---|---|---|\n");
  for (std::size_t v = 0; v < kVariants.size(); ++v) {
    const VariantRun run = run_variant(a, images, dir.str(), v);
    results.push_back(run.mapper);
    const PoseErrors e = pose_errors(run.mapper, gt);
    errors.push_back(e);
    std::printf("| %s | %d | %.3f | %.2f / %.2f | %.2f | %.1f | %.1f |\n", kVariants[v].name,
                run.mapper.registered, run.mapper.reprojection_error, e.median_rotation,
                e.worst_rotation, e.median_translation, run.verify_seconds, run.mapper.seconds);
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

// What a verification kept of the matches the GT calls outliers: over the GT pairs, the matches
// farther than |outlier_px| (Sampson, in the stored images' pixels) from the GT F's epipolar
// lines, and how many of them |database| holds as inliers.
struct GtOutliers {
  std::int64_t matches = 0, outliers = 0, kept = 0;
};

GtOutliers gt_outliers_kept(const std::string& database, const std::vector<PairEntry>& gt,
                            double outlier_px) {
  const ColmapDatabase db(database, ColmapDatabase::Access::kReadOnly);
  std::map<std::string, std::int64_t> id;
  for (const DatabaseImage& image : db.images()) id[image.name] = image.image_id;
  const auto matrix = [](const std::array<double, 9>& m) {
    return Eigen::Matrix<double, 3, 3, Eigen::RowMajor>(m.data());
  };
  GtOutliers out;
  for (const PairEntry& e : gt) {
    const std::int64_t i0 = id.at(e.image0), i1 = id.at(e.image1);
    Eigen::Matrix3d tx;
    tx << 0, -e.t[2], e.t[1], e.t[2], 0, -e.t[0], -e.t[1], e.t[0], 0;
    const Eigen::Matrix3d F =
        matrix(e.K1).inverse().transpose() * tx * matrix(e.R) * matrix(e.K0).inverse();
    const std::vector<cv::Point2f> k0 = db.keypoints(i0), k1 = db.keypoints(i1);
    const auto project = [](cv::Point2f p) {
      return Eigen::Vector3d(colmap_to_project_pixel(p.x), colmap_to_project_pixel(p.y), 1);
    };
    const std::optional<TwoViewGeometry> g = db.two_view_geometry(i0, i1);
    std::set<std::array<std::uint32_t, 2>> inliers;
    if (g) inliers.insert(g->inliers.begin(), g->inliers.end());
    for (const auto& m : db.matches(i0, i1)) {
      const Eigen::Vector3d x0 = project(k0[m[0]]), x1 = project(k1[m[1]]);
      const Eigen::Vector3d Fx0 = F * x0, Ftx1 = F.transpose() * x1;
      const double sampson = std::abs(x1.dot(Fx0)) /
                             std::sqrt(Fx0.head<2>().squaredNorm() + Ftx1.head<2>().squaredNorm());
      ++out.matches;
      if (sampson <= outlier_px) continue;
      ++out.outliers;
      out.kept += inliers.count(m);
    }
  }
  return out;
}

// The target on a Strecha scene with its LiDAR-registered GT, small: entry-P10's 10 views
// (1536x1024; the validation scene of both models, trained on by neither), SIFT on them shrunk
// to kMaxSize px (COLMAP's max_image_size: keypoints stay in the stored pixels, where the GT K
// holds), kFeatures features, one SIMPLE_RADIAL camera with the GT focal as its prior and the
// principal point at the centre (as tools/reconstruct_colmap.sh sets it). Pose errors are
// `oanet colmap-compare`'s over the scene's 35 GT pairs. COLMAP's mapper filters outliers well
// by itself (with every match an inlier it is as accurate here: docs/colmap.md), so the test
// also checks the verification directly: of the matches farther than kOutlierPx from the GT's
// epipolar lines, (b) and (c) may keep at most kKeptOutliers: a colmap-verify that kept every
// match passed every other check here (2026-12-25). Measured 2026-12-25 in ten runs ((b) in
// nine): (a) registered 10 / 10, median rotation error 0.18 deg, translation 0.33-0.36 deg, and
// kept 55-57% of about 980 GT outliers (of 10,700 matches; the last four runs); (c) 10 / 10,
// 0.15-0.19 deg, 0.34-0.43 deg, 5-10%; (b) 10 / 10, 0.22-0.31 deg (worse than (a), so not
// checked), 0.36-0.60 deg, 12-13%. 10 s at a load average of 4, 2-6 min at 8-15 on the 2 cores.
TEST(ColmapEndToEnd, EntryP10WithRansacRegistersAsManyImagesAsColmapsVerification) {
  constexpr int kMaxSize = 640, kFeatures = 1000;
  constexpr double kRotationSpread = 0.1, kTranslationSpread = 0.25;  // degrees
  constexpr double kOutlierPx = 8, kKeptOutliers = 0.25;
  const std::string scene = shared_path("data/strecha_entry_p10");
  if (scene.empty()) GTEST_SKIP() << "../shared/data not present";
  if (!colmap_on_path()) GTEST_SKIP() << "colmap is not on PATH";
  const std::string images = scene + "/images", gt_path = scene + "/pairs_with_gt.txt";
  const std::vector<PairEntry> gt = read_pairs_file(gt_path);
  const cv::Mat first = cv::imread(images + "/" + gt.front().image0, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(first.empty());
  const double f = (gt.front().K0[0] + gt.front().K0[4]) / 2;  // every view has the same K
  const TempPath dir("");
  fs::create_directories(dir.str());
  const std::string matched = dir.str() + "/matched.db";
  ASSERT_TRUE(colmap_features_and_matches(
      matched, images, nullptr, kFeatures,
      "--ImageReader.single_camera 1 --ImageReader.camera_params " + std::to_string(f) + "," +
          std::to_string(first.cols / 2.0) + "," + std::to_string(first.rows / 2.0) +
          ",0 --SiftExtraction.max_image_size " + std::to_string(kMaxSize)));
  std::printf(
      "| variant | registered | reprojection (px) | rot. median / worst (deg) | "
      "transl. median / worst (deg) | GT outliers kept | verify (s) | mapper (s) |\n"
      "|---|---|---|---|---|---|---|---|\n");
  struct Result {
    VariantRun run;
    PoseComparison errors;
    GtOutliers outliers;
  };
  std::vector<Result> results;
  for (std::size_t v = 0; v < kVariants.size(); ++v) {
    Result r{run_variant(matched, images, dir.str(), v), {}, {}};
    if (r.run.mapper.registered > 0)
      r.errors = compare_with_ground_truth(r.run.mapper.model, gt, gt_path);
    r.outliers = gt_outliers_kept(dir.str() + "/" + std::to_string(v) + ".db", gt, kOutlierPx);
    std::printf(
        "| %s | %d / 10 | %.3f | %.2f / %.2f | %.2f / %.2f | %lld of %lld (of %lld) | %.1f | "
        "%.1f |\n",
        kVariants[v].name, r.run.mapper.registered, r.run.mapper.reprojection_error,
        r.errors.rotation_deg.median, r.errors.rotation_deg.worst, r.errors.translation_deg.median,
        r.errors.translation_deg.worst, static_cast<long long>(r.outliers.kept),
        static_cast<long long>(r.outliers.outliers), static_cast<long long>(r.outliers.matches),
        r.run.verify_seconds, r.run.mapper.seconds);
    results.push_back(r);
  }
  const Result &a = results[0], &b = results[1], &c = results[2];
  ASSERT_GT(a.run.mapper.registered, 0) << "COLMAP's own verification gave the mapper nothing";
  ASSERT_GT(a.outliers.outliers, 100) << "too few GT outliers to judge the verification by";
  EXPECT_GE(b.run.mapper.registered, a.run.mapper.registered);
  EXPECT_GE(c.run.mapper.registered, a.run.mapper.registered);
  // No worse, within what repeated runs of COLMAP itself vary by here.
  EXPECT_LE(c.errors.rotation_deg.median, a.errors.rotation_deg.median + kRotationSpread);
  EXPECT_LE(c.errors.rotation_deg.worst, a.errors.rotation_deg.worst + kRotationSpread);
  EXPECT_LE(c.errors.translation_deg.median, a.errors.translation_deg.median + kTranslationSpread);
  for (const Result* r : {&b, &c})
    EXPECT_LE(r->outliers.kept, kKeptOutliers * static_cast<double>(r->outliers.outliers));
}

}  // namespace
}  // namespace oanet::test
