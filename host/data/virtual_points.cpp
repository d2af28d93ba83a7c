#include "host/data/virtual_points.h"

#include <opencv2/calib3d.hpp>

namespace oanet {
namespace {
constexpr int kGridSide = 20;  // arange(−1, 1, 0.1) has 20 values
}

std::vector<float> virtual_correspondences(const std::array<double, 9>& E) {
  // The published code builds the grid in float32 before the correction: keep that rounding.
  cv::Mat grid(1, kVirtualPoints, CV_64FC2);  // 1×400 (x, y)
  for (int k = 0; k < kVirtualPoints; ++k) {
    const float x = static_cast<float>(-1.0 + 0.1 * (k % kGridSide));
    const float y = static_cast<float>(-1.0 + 0.1 * (k / kGridSide));
    grid.at<cv::Vec2d>(0, k) = cv::Vec2d(x, y);
  }
  const cv::Mat e(3, 3, CV_64F, const_cast<double*>(E.data()));
  cv::Mat corrected1, corrected2;  // 1×400 (x, y) each
  cv::correctMatches(e, grid, grid, corrected1, corrected2);
  std::vector<float> virt(static_cast<std::size_t>(kVirtualPoints) * 4);  // 400×4
  for (int k = 0; k < kVirtualPoints; ++k) {
    const cv::Vec2d a = corrected1.at<cv::Vec2d>(0, k), b = corrected2.at<cv::Vec2d>(0, k);
    virt[4 * k] = static_cast<float>(a[0]);
    virt[4 * k + 1] = static_cast<float>(a[1]);
    virt[4 * k + 2] = static_cast<float>(b[0]);
    virt[4 * k + 3] = static_cast<float>(b[1]);
  }
  return virt;
}

}  // namespace oanet
