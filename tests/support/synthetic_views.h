// Small real images for the match tests, made in the test: a random texture on a plane seen by
// camera 0, and the same plane seen by camera 1 after a known motion (X1 = R X0 + t), so the
// second image is the first warped by the plane's homography H = K (R + t nᵀ / d) K⁻¹ and the
// ground-truth pose is exact.
#pragma once
#include <array>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <cmath>
#include <cstdint>


namespace oanet::test {

struct SyntheticViews {
  cv::Mat image0, image1;    // CV_8UC3
  double fx = 0, fy = 0, cx = 0, cy = 0;  // both cameras
  std::array<double, 9> R{};  // row-major
  std::array<double, 3> t{};
};

// Blobs and blurred noise: corners and blobs at several scales for SIFT.
inline cv::Mat random_texture(int width, int height, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(height, width, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::Mat image;
  cv::cvtColor(noise, image, cv::COLOR_GRAY2BGR);
  for (int i = 0; i < width * height / 400; ++i) {
    const cv::Point centre(rng.uniform(0, width), rng.uniform(0, height));
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
    if (i % 2)
      cv::circle(image, centre, rng.uniform(2, 12), colour, cv::FILLED);
    else
      cv::rectangle(image, cv::Rect(centre, cv::Size(rng.uniform(3, 20), rng.uniform(3, 20))),
                    colour, cv::FILLED);
  }
  return image;
}

// |width|×|height| views; camera 1 is turned by 4° about y and moved sideways.
inline SyntheticViews synthetic_views(int width, int height, std::uint64_t seed = 1) {
  SyntheticViews v;
  v.fx = v.fy = 0.9 * width;
  v.cx = (width - 1) / 2.0;
  v.cy = (height - 1) / 2.0;
  const double a = 4 * CV_PI / 180;
  const cv::Matx33d R(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
  const cv::Vec3d t(0.3, 0.05, 0.02);
  const double depth = 4;  // the plane z = depth in camera 0
  const cv::Matx33d K(v.fx, 0, v.cx, 0, v.fy, v.cy, 0, 0, 1);
  const cv::Matx33d H = K * (R + t * cv::Vec3d(0, 0, 1).t() * (1 / depth)) * K.inv();
  v.image0 = random_texture(width, height, seed);
  cv::warpPerspective(v.image0, v.image1, H, v.image0.size(), cv::INTER_LINEAR,
                      cv::BORDER_REFLECT);
  for (int i = 0; i < 9; ++i) v.R[static_cast<std::size_t>(i)] = R.val[i];
  for (int i = 0; i < 3; ++i) v.t[static_cast<std::size_t>(i)] = t[i];
  return v;
}

}  // namespace oanet::test
