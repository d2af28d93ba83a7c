// COLMAP's camera models: names, ids, parameter counts, the pixel convention, K, and the
// distortion and its inverse, against hand-computed values and OpenCV's own distortion model.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

#include "host/colmap/camera_model.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

using test::expect_error_naming;

constexpr std::array<CameraModel, 5> kAll = {CameraModel::kSimplePinhole, CameraModel::kPinhole,
                                             CameraModel::kSimpleRadial, CameraModel::kRadial,
                                             CameraModel::kOpenCV};

// A 640x480 camera of each model with COLMAP's default principal point (the image centre in its
// pixels) moved a little, and distortion as strong as a wide consumer lens.
Camera camera_of(CameraModel model) {
  Camera c{model, 640, 480, {}};
  switch (model) {
    case CameraModel::kSimplePinhole:
      c.params = {500, 321, 238};
      break;
    case CameraModel::kPinhole:
      c.params = {500, 520, 321, 238};
      break;
    case CameraModel::kSimpleRadial:
      c.params = {500, 321, 238, -0.12};
      break;
    case CameraModel::kRadial:
      c.params = {500, 321, 238, -0.2, 0.05};
      break;
    case CameraModel::kOpenCV:
      c.params = {500, 520, 321, 238, -0.2, 0.05, 0.002, -0.003};
      break;
  }
  return c;
}

TEST(CameraModel, NamesIdsAndParameterCountsAreColmaps) {
  const std::array<const char*, 5> names = {"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL",
                                            "OPENCV"};
  const std::array<int, 5> counts = {3, 4, 4, 5, 8};
  for (int id = 0; id < 5; ++id) {
    const CameraModel m = kAll[static_cast<std::size_t>(id)];
    EXPECT_EQ(camera_model_id(m), id);
    EXPECT_STREQ(camera_model_name(m), names[static_cast<std::size_t>(id)]);
    EXPECT_EQ(camera_model_from_name(names[static_cast<std::size_t>(id)]), m);
    EXPECT_EQ(camera_model_from_id(id), m);
    EXPECT_EQ(camera_param_count(m), counts[static_cast<std::size_t>(id)]);
  }
  EXPECT_FALSE(camera_model_from_name("OPENCV_FISHEYE"));
  EXPECT_FALSE(camera_model_from_name("pinhole"));  // COLMAP's names are upper case
  EXPECT_FALSE(camera_model_from_id(5));
  EXPECT_FALSE(camera_model_from_id(-1));
  EXPECT_NE(supported_camera_models().find("OPENCV (4)"), std::string::npos);
}

TEST(CameraModel, ColmapPixelsAreHalfAPixelLargerThanTheProjects) {
  // COLMAP's upper-left pixel centre (0.5, 0.5) is the project's (0, 0); its default principal
  // point, the image centre (W/2, H/2), is the project's ((W-1)/2, (H-1)/2).
  EXPECT_EQ(colmap_to_project_pixel(0.5), 0.0);
  EXPECT_EQ(project_to_colmap_pixel(colmap_to_project_pixel(123.25)), 123.25);
  const Camera c{CameraModel::kPinhole, 640, 480, {500, 510, 320, 240}};
  const std::array<double, 9> K = intrinsics_matrix(c);
  EXPECT_EQ(K, (std::array<double, 9>{500, 0, 319.5, 0, 510, 239.5, 0, 0, 1}));
  const Camera s{CameraModel::kSimpleRadial, 640, 480, {500, 320, 240, 0.1}};
  EXPECT_EQ(intrinsics_matrix(s), (std::array<double, 9>{500, 0, 319.5, 0, 500, 239.5, 0, 0, 1}));
}

TEST(CameraModel, DistortionMatchesHandComputedValues) {
  // SIMPLE_RADIAL, f 100, COLMAP principal point (50.5, 40.5), k 0.1: the normalized (0.2, 0.1)
  // has r² 0.05, so it moves by the factor 1.005 to (0.201, 0.1005), i.e. COLMAP pixel
  // (70.6, 50.55), the project's (70.1, 50.05).
  const Camera c{CameraModel::kSimpleRadial, 100, 80, {100, 50.5, 40.5, 0.1}};
  const Eigen::Vector2d d = distort_normalized(c, {0.2, 0.1});
  EXPECT_NEAR(d.x(), 0.201, 1e-15);
  EXPECT_NEAR(d.y(), 0.1005, 1e-15);
  const Eigen::Vector2d p = distort_pixel(c, {100 * 0.2 + 50, 100 * 0.1 + 40});
  EXPECT_NEAR(p.x(), 70.1, 1e-12);
  EXPECT_NEAR(p.y(), 50.05, 1e-12);
  // OPENCV tangential terms alone (k = 0, p1 0.01, p2 0.02) at (0.3, -0.2): r² 0.13,
  // du = 2·p1·u·v + p2·(r² + 2u²) = -0.0012 + 0.0062, dv = 2·p2·u·v + p1·(r² + 2v²) = -0.0024 +
  // 0.0021.
  const Camera t{CameraModel::kOpenCV, 100, 80, {100, 100, 50, 40, 0, 0, 0.01, 0.02}};
  const Eigen::Vector2d dt = distort_normalized(t, {0.3, -0.2});
  EXPECT_NEAR(dt.x(), 0.3 + 0.005, 1e-15);
  EXPECT_NEAR(dt.y(), -0.2 - 0.0003, 1e-15);
}

TEST(CameraModel, OpenCVModelIsOpenCVsDistortionInTheProjectsPixels) {
  // cv::projectPoints with distortion (k1, k2, p1, p2) and K = intrinsics_matrix (project
  // pixels) must land where distort_pixel puts the distortion-free projection: same model,
  // same pixel convention.
  const Camera c = camera_of(CameraModel::kOpenCV);
  const std::array<double, 9> K = intrinsics_matrix(c);
  const cv::Matx33d Kcv(K.data());
  const cv::Vec4d dist(c.params[4], c.params[5], c.params[6], c.params[7]);
  std::vector<cv::Point3d> points;
  for (double u = -0.5; u <= 0.5; u += 0.25)
    for (double v = -0.4; v <= 0.4; v += 0.2) points.emplace_back(u, v, 1.0);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), Kcv, dist, projected);
  std::vector<cv::Point2d> undistorted;
  cv::undistortPoints(
      projected, undistorted, Kcv, dist, cv::noArray(), Kcv,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d ideal(K[0] * points[i].x + K[2], K[4] * points[i].y + K[5]);
    const Eigen::Vector2d ours = distort_pixel(c, ideal);
    EXPECT_NEAR(ours.x(), projected[i].x, 1e-9) << i;
    EXPECT_NEAR(ours.y(), projected[i].y, 1e-9) << i;
    const Eigen::Vector2d back = undistort_pixel(c, {projected[i].x, projected[i].y});
    EXPECT_NEAR(back.x(), ideal.x(), 1e-9) << i;
    EXPECT_NEAR(back.y(), ideal.y(), 1e-9) << i;
    EXPECT_NEAR(back.x(), undistorted[i].x, 1e-3) << i;  // OpenCV iterates in float steps
    EXPECT_NEAR(back.y(), undistorted[i].y, 1e-3) << i;
  }
}

TEST(CameraModel, UndistortionInvertsDistortionOverTheWholeImage) {
  for (CameraModel m : kAll) {
    const Camera c = camera_of(m);
    double worst = 0;
    for (double x = 0; x <= 639; x += 31.9)
      for (double y = 0; y <= 479; y += 23.9) {
        const Eigen::Vector2d pixel(x, y);
        const Eigen::Vector2d ideal = undistort_pixel(c, pixel);
        worst = std::max(worst, (distort_pixel(c, ideal) - pixel).norm());
        worst = std::max(worst, (undistort_pixel(c, distort_pixel(c, pixel)) - pixel).norm());
        if (!has_distortion(c)) {
          EXPECT_EQ(ideal, pixel) << camera_model_name(m);
        }
      }
    EXPECT_LT(worst, 1e-8) << camera_model_name(m);
  }
  EXPECT_TRUE(has_distortion(camera_of(CameraModel::kRadial)));
  EXPECT_FALSE(has_distortion(camera_of(CameraModel::kPinhole)));
  // Barrel distortion pulls the corners in: undistorting moves them out, away from the centre.
  const Camera r = camera_of(CameraModel::kSimpleRadial);
  EXPECT_LT(undistort_pixel(r, {0, 0}).x(), 0.0);
  EXPECT_GT(undistort_pixel(r, {639, 479}).y(), 479.0);
}

TEST(CameraModelBadInput, ParametersAreCheckedAndAnUninvertiblePointIsAnError) {
  Camera c = camera_of(CameraModel::kPinhole);
  EXPECT_EQ(why_not_a_camera(c), "");
  c.params.pop_back();
  EXPECT_NE(why_not_a_camera(c).find("3 parameters, PINHOLE needs 4 (fx, fy, cx, cy)"),
            std::string::npos);
  expect_error_naming([&] { intrinsics_matrix(c); }, {"PINHOLE needs 4"});
  c = camera_of(CameraModel::kOpenCV);
  c.params[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(why_not_a_camera(c).find("parameter 5"), std::string::npos);
  c = camera_of(CameraModel::kPinhole);
  c.params[1] = 0;
  EXPECT_NE(why_not_a_camera(c).find("focal length"), std::string::npos);
  c = camera_of(CameraModel::kSimplePinhole);
  c.width = 0;
  EXPECT_NE(why_not_a_camera(c).find("0x480"), std::string::npos);
  // k = -1: u (1 − r²) reaches at most 2/(3√3) ≈ 0.385, so a distorted radius of 0.5 has no
  // undistorted point at all.
  const Camera strong{CameraModel::kSimpleRadial, 640, 480, {500, 320, 240, -1.0}};
  expect_error_naming(
      [&] {
        undistort_normalized(strong, {0.5, 0.0});
      },
      {"cannot undistort", "(0.5, 0)", "SIMPLE_RADIAL", "-1"});
  const Eigen::Vector2d inside = undistort_normalized(strong, {0.3, 0.0});
  EXPECT_LT(inside.x(), 1 / std::sqrt(3.0));  // the root before the fold, not the one beyond
  EXPECT_NEAR(distort_normalized(strong, inside).x(), 0.3, 1e-12);
}

}  // namespace
}  // namespace oanet
