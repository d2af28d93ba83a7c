#include "host/match/image_keypoints.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace oanet {

ImageKeypoints sift_keypoints(const cv::Mat& image, const SiftOptions& sift, int max_size,
                              const std::string& name) {
  ImageKeypoints out;
  out.size = image.size();
  const int longer = std::max(image.cols, image.rows);
  if (max_size <= 0 || longer <= max_size) {
    out.features = extract_sift(image, sift, name);
    return out;
  }
  out.scale = static_cast<double>(max_size) / longer;
  const cv::Size small(std::max(1, static_cast<int>(std::lround(image.cols * out.scale))),
                       std::max(1, static_cast<int>(std::lround(image.rows * out.scale))));
  cv::Mat resized;
  cv::resize(image, resized, small, 0, 0, cv::INTER_AREA);
  out.features = extract_sift(resized, sift, name);
  // The exact per-axis factors of the resized image, so the mapping is exact at the borders.
  const double sx = static_cast<double>(small.width) / image.cols;
  const double sy = static_cast<double>(small.height) / image.rows;
  for (cv::Point2f& p : out.features.points)
    p = cv::Point2f(static_cast<float>((p.x + 0.5) / sx - 0.5),
                    static_cast<float>((p.y + 0.5) / sy - 0.5));
  return out;
}

}  // namespace oanet
