// A reconstruction against ground truth: exact under any similarity of the model, a known
// rotation error where one camera is turned (in its pairs and in its aligned orientation),
// unregistered images left out and listed, the JSON report, and `oanet colmap-compare`. With
// ../shared, the committed castle-P19 reconstruction (tests/fixtures/colmap_castle_p19, made by
// tools/reconstruct_colmap.sh) against the scene's GT.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "host/colmap/colmap_dump.h"
#include "host/colmap/pose_comparison.h"
#include "tests/colmap/synthetic_model.h"
#include "tests/support/cli_run.h"
#include "tests/support/compare.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

const Camera kCamera{CameraModel::kPinhole, 640, 480, {500, 500, 320, 240}};

Reconstruction scene() { return test::synthetic_reconstruction(kCamera, 6, 8, 400); }

// Every pair of the scene with its poses, as a GT pairs file would list it.
std::vector<PairEntry> ground_truth(const Reconstruction& m) {
  PairSelectionOptions all;
  all.min_shared_points = 1;
  all.max_rotation_deg = 180;
  return colmap_pair_entries(m, select_pairs(m, all));
}

// The same reconstruction in another frame: X' = s·Q·X + d for every world point.
Reconstruction moved(Reconstruction m, double s, const Eigen::Matrix3d& Q,
                     const Eigen::Vector3d& d) {
  for (auto& [id, im] : m.images) {
    const Eigen::Matrix3d R = im.R * Q.transpose();
    im.t = s * im.t - R * d;
    im.R = R;
  }
  return m;
}

// One of the six cameras turned by |deg| in its own frame: the least-squares alignment of the
// orientations turns the model by phi = atan2(sin deg, 5 + cos deg) about the same axis, so the
// five others are off by phi and the turned one by deg - phi.
void expect_one_turned_orientation(const PoseComparison& c, double deg) {
  const double phi = std::atan2(std::sin(deg * M_PI / 180), 5 + std::cos(deg * M_PI / 180));
  EXPECT_NEAR(c.orientation_deg.median, phi * 180 / M_PI, 1e-9);
  EXPECT_NEAR(c.orientation_deg.worst, deg - phi * 180 / M_PI, 1e-9);
}

TEST(PoseComparison, AnySimilarityOfTheModelGivesNoError) {
  const Reconstruction m = scene();
  const std::vector<PairEntry> gt = ground_truth(m);
  ASSERT_GE(gt.size(), 10u);
  const Eigen::Matrix3d Q =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const PoseComparison c = compare_with_ground_truth(moved(m, 0.25, Q, {3, -1, 2}), gt, "gt.txt");
  EXPECT_EQ(c.gt_pairs, static_cast<std::int64_t>(gt.size()));
  EXPECT_EQ(c.pairs.size(), gt.size());
  EXPECT_TRUE(c.unregistered.empty());
  EXPECT_LT(c.rotation_deg.worst, 1e-6);
  EXPECT_LT(c.translation_deg.worst, 1e-6);
  EXPECT_EQ(c.aligned_cameras, 6);
  EXPECT_LT(c.centre_error.worst, 1e-9);
  EXPECT_LT(c.orientation_deg.worst, 1e-6);
  EXPECT_NEAR(c.scale, 4.0, 1e-9);  // model units are a quarter of the GT's
}

TEST(PoseComparison, ATurnedCameraShowsItsAngleInItsPairsOnly) {
  Reconstruction m = scene();
  const std::vector<PairEntry> gt = ground_truth(m);
  ColmapImage& turned = m.images.at(3);
  const Eigen::Vector3d centre = -turned.R.transpose() * turned.t;
  turned.R = Eigen::AngleAxisd(1.5 * M_PI / 180, Eigen::Vector3d::UnitX()) * turned.R;
  turned.t = -turned.R * centre;  // turned about its own centre
  const PoseComparison c = compare_with_ground_truth(m, gt, "gt.txt");
  for (const PairPoseError& p : c.pairs) {
    const bool involved = p.image0 == turned.name || p.image1 == turned.name;
    EXPECT_NEAR(p.rotation_deg, involved ? 1.5 : 0.0, 1e-9) << p.image0 << " " << p.image1;
    if (!involved) {
      EXPECT_LT(p.translation_deg, 1e-6);
    }
  }
  EXPECT_NEAR(c.rotation_deg.worst, 1.5, 1e-9);
  EXPECT_LT(c.centre_error.worst, 1e-9);  // centres unchanged
  expect_one_turned_orientation(c, 1.5);
}

TEST(PoseComparison, OrientationsAreComparedInTheAlignedFrame) {
  // The model in another frame, one camera turned there: the alignment undoes the frame, on
  // cameras along a line, where the centres alone leave the rotation about it free.
  Reconstruction m = scene();
  const std::vector<PairEntry> gt = ground_truth(m);
  const Eigen::Matrix3d Q =
      Eigen::AngleAxisd(-1.1, Eigen::Vector3d(0, 1, 2).normalized()).toRotationMatrix();
  m = moved(m, 3.0, Q, {-2, 5, 1});
  ColmapImage& turned = m.images.at(4);
  const Eigen::Vector3d centre = -turned.R.transpose() * turned.t;
  turned.R = Eigen::AngleAxisd(2.5 * M_PI / 180, Eigen::Vector3d::UnitY()) * turned.R;
  turned.t = -turned.R * centre;
  const PoseComparison c = compare_with_ground_truth(m, gt, "gt.txt");
  EXPECT_EQ(c.aligned_cameras, 6);
  EXPECT_LT(c.centre_error.worst, 1e-9);
  expect_one_turned_orientation(c, 2.5);
  const nlohmann::json j = nlohmann::json::parse(pose_comparison_json(c, "m", "gt.txt"));
  EXPECT_NEAR(j["orientation_deg"]["worst"].get<double>(), c.orientation_deg.worst, 1e-9);
}

TEST(PoseComparison, UnregisteredImagesAreLeftOutAndListed) {
  Reconstruction m = scene();
  const std::vector<PairEntry> gt = ground_truth(m);
  const std::string gone = m.images.at(2).name;
  m.images.erase(2);
  const PoseComparison c = compare_with_ground_truth(m, gt, "gt.txt");
  EXPECT_EQ(c.unregistered, std::vector<std::string>{gone});
  for (const PairPoseError& p : c.pairs) EXPECT_TRUE(p.image0 != gone && p.image1 != gone);
  EXPECT_LT(c.pairs.size(), gt.size());
  EXPECT_EQ(c.aligned_cameras, 5);
  const nlohmann::json j = nlohmann::json::parse(pose_comparison_json(c, "m", "gt.txt"));
  EXPECT_EQ(j["unregistered"][0], gone);
  EXPECT_EQ(j["compared_pairs"], c.pairs.size());
  EXPECT_EQ(j["pairs"].size(), c.pairs.size());
  EXPECT_NEAR(j["rotation_deg"]["worst"].get<double>(), c.rotation_deg.worst, 1e-9);
  for (auto it = m.images.begin(); it != m.images.end();) it = m.images.erase(it);
  test::expect_error_naming([&] { compare_with_ground_truth(m, gt, "gt.txt"); },
                            {"gt.txt", "none of its", "registered"});
}

TEST(PoseComparisonCommand, PrintsTheFiguresAndJson) {
  const Reconstruction m = scene();
  test::TempPath dir("");
  test::write_binary_model(m, dir.str() + "/model");
  std::string text;
  for (const PairEntry& e : ground_truth(m)) text += format_pair_line(e);
  std::ofstream(dir.str() + "/gt.txt") << text;
  test::CliResult r =
      test::run_cli("colmap-compare " + dir.str() + "/model " + dir.str() + "/gt.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rotation error:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("camera orientations after rotation alignment"), std::string::npos)
      << r.output;
  r = test::run_cli_stdout("colmap-compare " + dir.str() + "/model " + dir.str() +
                           "/gt.txt --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["aligned_cameras"], 6);
  r = test::run_cli("colmap-compare " + dir.str() + "/nothing " + dir.str() + "/gt.txt");
  EXPECT_EQ(r.exit_code, 3) << r.output;
}

// The pseudo-GT target: COLMAP's castle-P19 (19 images, focal prior from the GT K,
// tools/reconstruct_colmap.sh; poses only, docs/colmap.md) within 0.5° median rotation error of
// the GT over its 51 pairs. Measured 2026-12-25: rotation 0.28° median, 0.99° worst; translation
// direction 0.60° median, 2.9° worst; centres 0.15 m median after alignment; orientations 0.39°
// median, 0.74° worst.
TEST(PoseComparisonShared, CastleP19ReconstructionMatchesTheGroundTruth) {
  const std::string gt = test::shared_path("data/strecha_castle_p19/pairs_with_gt.txt");
  if (gt.empty()) GTEST_SKIP() << "../shared/data not present";
  const Reconstruction m = read_reconstruction(test::fixture_path("colmap_castle_p19"));
  const PoseComparison c = compare_with_ground_truth(m, read_pairs_file(gt), gt);
  EXPECT_EQ(c.pairs.size(), 51u);
  EXPECT_LT(c.rotation_deg.median, 0.5);
  EXPECT_LT(c.rotation_deg.worst, 1.5);
  EXPECT_LT(c.translation_deg.median, 1.0);
  EXPECT_LT(c.translation_deg.worst, 4.0);
  EXPECT_EQ(c.aligned_cameras, 19);
  EXPECT_LT(c.centre_error.median, 0.3);  // metres, in a courtyard about 40 m across
  EXPECT_LT(c.orientation_deg.median, 0.5);
  EXPECT_LT(c.orientation_deg.worst, 1.5);
}

}  // namespace
}  // namespace oanet
