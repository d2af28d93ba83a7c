// `oanet dump --colmap`: a textured plane rendered through two distorted COLMAP cameras (OPENCV
// and RADIAL) at known poses, its model written in COLMAP's layout. The pairs file reads back
// through the project's pairs reader, and the dumped keypoints, undistorted by their cameras,
// satisfy the ground-truth E to a fraction of a pixel (without undistortion they do not).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/colmap/colmap_dump.h"
#include "host/data/dataset.h"
#include "tests/colmap/synthetic_model.h"
#include "tests/support/cli_run.h"
#include "tests/support/expect_error.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::TempPath;

constexpr double kDepth = 5;            // the textured plane Z = 5 (world = camera 0)
constexpr double kTexelsPerUnit = 160;  // texture pixels per world unit on the plane

const Camera kCamera0{
    CameraModel::kOpenCV, 640, 480, {500, 505, 330, 236, -0.25, 0.08, 0.001, -0.0015}};
const Camera kCamera1{CameraModel::kRadial, 640, 480, {480, 322, 242, -0.2, 0.05}};

// The plane point a pixel of |image| sees, in world units.
Eigen::Vector3d plane_point(const Camera& c, const ColmapImage& image, const Eigen::Vector2d& px) {
  const std::array<double, 9> K = intrinsics_matrix(c);
  const Eigen::Vector2d u = undistort_pixel(c, px);
  const Eigen::Vector3d ray =
      image.R.transpose() * Eigen::Vector3d((u.x() - K[2]) / K[0], (u.y() - K[5]) / K[4], 1);
  const Eigen::Vector3d centre = -image.R.transpose() * image.t;
  return centre + ray * ((kDepth - centre.z()) / ray.z());
}

// What |image| sees through its distorted camera, by inverse mapping every pixel to the plane.
cv::Mat render(const cv::Mat& texture, const Camera& c, const ColmapImage& image) {
  cv::Mat map_x(static_cast<int>(c.height), static_cast<int>(c.width), CV_32F);
  cv::Mat map_y(map_x.size(), CV_32F);
  for (int y = 0; y < map_x.rows; ++y)
    for (int x = 0; x < map_x.cols; ++x) {
      const Eigen::Vector3d P = plane_point(c, image, {x, y});
      map_x.at<float>(y, x) = static_cast<float>(P.x() * kTexelsPerUnit + texture.cols / 2.0);
      map_y.at<float>(y, x) = static_cast<float>(P.y() * kTexelsPerUnit + texture.rows / 2.0);
    }
  cv::Mat out;
  cv::remap(texture, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

// Two images of the plane (camera 1 turned 8° about y and moved), their model with 3-D points on
// the plane seen by both, written as text to |dir|/model and the images to |dir|/images.
Reconstruction write_scene(const std::string& dir) {
  Reconstruction m;
  m.cameras[1] = kCamera0;
  m.cameras[2] = kCamera1;
  ColmapImage a, b;
  a.id = 1, a.name = "a.png", a.camera_id = 1;
  b.id = 2, b.name = "b.png", b.camera_id = 2;
  b.R = Eigen::AngleAxisd(8 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  b.t = -b.R * Eigen::Vector3d(0.8, 0.05, 0.1);
  m.images[1] = a;
  m.images[2] = b;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479);
  for (std::uint64_t id = 1; id <= 300; ++id) {
    const Eigen::Vector3d X = plane_point(kCamera0, a, {u(rng), v(rng)});
    std::vector<Eigen::Vector2d> seen;
    for (const auto* im : {&m.images[1], &m.images[2]}) {
      const Camera& c = m.cameras.at(im->camera_id);
      const Eigen::Vector3d Xc = im->R * X + im->t;
      const std::array<double, 9> K = intrinsics_matrix(c);
      const Eigen::Vector2d p =
          distort_pixel(c, {K[0] * Xc.x() / Xc.z() + K[2], K[4] * Xc.y() / Xc.z() + K[5]});
      if (p.x() >= 0 && p.y() >= 0 && p.x() <= 639 && p.y() <= 479) seen.push_back(p);
    }
    if (seen.size() < 2) continue;
    Point3D point;
    point.xyz = X;
    for (int k = 0; k < 2; ++k) {
      ColmapImage& im = m.images[static_cast<std::uint32_t>(k + 1)];
      point.track.push_back({im.id, static_cast<std::uint32_t>(im.points2D.size())});
      im.points2D.push_back(seen[static_cast<std::size_t>(k)]);
      im.point3D_ids.push_back(static_cast<std::int64_t>(id));
    }
    m.points[id] = point;
  }
  const cv::Mat texture = test::random_texture(1600, 1200, 11);
  std::filesystem::create_directories(dir + "/images");
  cv::imwrite(dir + "/images/a.png", render(texture, kCamera0, m.images[1]));
  cv::imwrite(dir + "/images/b.png", render(texture, kCamera1, m.images[2]));
  test::write_text_model(m, dir + "/model");
  return m;
}

PairSelectionOptions any_pair() {
  PairSelectionOptions o;
  o.min_shared_points = 20;
  return o;
}

// The symmetric epipolar distance of each dumped match in pixels (both images' distances, root
// of the summed squares, at the focal length of camera 0).
std::vector<double> epipolar_pixels(const std::string& dump) {
  Dataset d(dump);
  EXPECT_EQ(d.size(), 1);
  const PairRecord r = d.record(0);
  std::vector<double> px;
  for (std::int64_t i = 0; i < r.points; ++i) px.push_back(std::sqrt(r.ys[i]) * kCamera0.params[0]);
  return px;
}

double fraction_below(const std::vector<double>& v, double limit) {
  return static_cast<double>(
             std::count_if(v.begin(), v.end(), [&](double x) { return x < limit; })) /
         static_cast<double>(v.size());
}

TEST(ColmapDump, PairsFileReadsBackThroughThePairsReader) {
  TempPath dir("");
  const Reconstruction m = write_scene(dir.str());
  const Reconstruction read = read_reconstruction(dir.str() + "/model");
  const std::vector<SelectedPair> pairs = select_pairs(read, any_pair());
  ASSERT_EQ(pairs.size(), 1u);
  const std::vector<PairEntry> entries = colmap_pair_entries(read, pairs);
  std::string text;
  for (const PairEntry& e : entries) text += format_pair_line(e);
  const std::vector<PairEntry> back = parse_pairs(text, "pairs.txt");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].image0, "a.png");
  EXPECT_EQ(back[0].image1, "b.png");
  EXPECT_EQ(back[0].K0, intrinsics_matrix(kCamera0));  // exact: 17 digits
  EXPECT_EQ(back[0].K1, intrinsics_matrix(kCamera1));
  EXPECT_EQ(back[0].R, entries[0].R);
  EXPECT_EQ(back[0].t, entries[0].t);
  EXPECT_EQ(back[0].K0[2], 329.5);  // COLMAP's principal point 330 is the project's 329.5
  // T_0to1 takes a plane point from camera 0 to camera 1.
  const Eigen::Vector3d X0(0.4, -0.3, kDepth);
  const Eigen::Vector3d X1 = m.images.at(2).R * X0 + m.images.at(2).t;
  for (int r = 0; r < 3; ++r) {
    double y = back[0].t[static_cast<std::size_t>(r)];
    for (int c = 0; c < 3; ++c) y += back[0].R[static_cast<std::size_t>(r * 3 + c)] * X0[c];
    EXPECT_NEAR(y, X1[r], 1e-12);
  }
}

TEST(ColmapDump, UndistortedKeypointsSatisfyTheGroundTruthE) {
  TempPath dir("");
  write_scene(dir.str());
  const Reconstruction m = read_reconstruction(dir.str() + "/model");
  const std::string out = dir.str() + "/dump.h5", pairs = dir.str() + "/pairs.txt";
  const ColmapDumpSummary s =
      write_colmap_dataset(m, any_pair(), dir.str() + "/images", out, pairs, {}, {});
  EXPECT_EQ(s.pairs, 1);
  EXPECT_EQ(s.dump.written, 1);
  EXPECT_EQ(read_pairs_file(pairs).size(), 1u);
  const std::vector<double> undistorted = epipolar_pixels(out);
  // The same pairs and K without undistortion: the keypoints far from the centre move by up to
  // tens of pixels, off their epipolar lines.
  const std::string raw = dir.str() + "/raw.h5";
  write_real_dataset(read_pairs_file(pairs), pairs, dir.str() + "/images", raw, {}, {});
  const std::vector<double> distorted = epipolar_pixels(raw);
  const double good = fraction_below(undistorted, 1.0), bad = fraction_below(distorted, 1.0);
  std::vector<double> sorted = undistorted;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t inliers = static_cast<std::size_t>(good * static_cast<double>(sorted.size()));
  ASSERT_GT(inliers, 200u);
  EXPECT_LT(sorted[inliers / 2], 0.3);  // the median match within 1 px lies well within it
  EXPECT_GT(good, 0.3);
  EXPECT_LT(bad, 0.6 * good) << "undistortion made no difference: " << bad << " vs " << good;
}

TEST(ColmapDumpBadInput, ImagesOfAnotherSizeThanTheCameraAreNamed) {
  TempPath dir("");
  write_scene(dir.str());
  const Reconstruction m = read_reconstruction(dir.str() + "/model");
  cv::Mat small;
  cv::resize(cv::imread(dir.str() + "/images/b.png"), small, {320, 240});
  cv::imwrite(dir.str() + "/images/b.png", small);
  test::expect_error_naming(
      [&] {
        write_colmap_dataset(m, any_pair(), dir.str() + "/images", dir.str() + "/d.h5",
                             dir.str() + "/p.txt", {}, {});
      },
      {"b.png", "320x240", "640x480", "--images"});
  PairSelectionOptions none = any_pair();
  none.min_shared_points = 100000;
  test::expect_error_naming(
      [&] {
        write_colmap_dataset(m, none, dir.str() + "/images", dir.str() + "/d.h5",
                             dir.str() + "/p.txt", {}, {});
      },
      {"no pair of its 2 images", "1 pairs share"});
  EXPECT_FALSE(std::filesystem::exists(dir.str() + "/d.h5"));
}

TEST(ColmapDumpCommand, WritesThePairsFileNextToTheDumpAndRefusesBadUsage) {
  TempPath dir("");
  write_scene(dir.str());
  const std::string model = dir.str() + "/model", images = dir.str() + "/images";
  const std::string out = dir.str() + "/scene.h5";
  test::CliResult r = test::run_cli("dump --colmap " + model + " --images " + images + " " + out +
                                    " --min-shared 20 --max-pairs-per-image 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("selected 1 pairs"), std::string::npos) << r.output;
  EXPECT_EQ(read_pairs_file(dir.str() + "/scene_pairs_with_gt.txt").size(), 1u);
  EXPECT_EQ(Dataset(out).size(), 1);
  EXPECT_EQ(test::run_cli("dump --colmap " + model + " " + out).exit_code, 2);  // no --images
  EXPECT_EQ(
      test::run_cli("dump --colmap " + model + " --images " + images + " a.txt " + out).exit_code,
      2);
  EXPECT_EQ(test::run_cli("dump --colmap " + model + " --images " + images + " " + out +
                          " --min-rotation 30 --max-rotation 20")
                .exit_code,
            2);
  std::filesystem::remove(model + "/points3D.txt");
  r = test::run_cli("dump --colmap " + model + " --images " + images + " " + out);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("points3D.txt"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace oanet
