// SIFT on an image of any size: `max_size` downscales it first (OpenCV INTER_AREA), and the
// keypoints are mapped back to the original pixels with the pixel-centre rule of the data README
// (x = (x' + 0.5) / s − 0.5, the inverse of cx' = s·(cx + 0.5) − 0.5), so every output and the
// intrinsics stay in original pixels: normalizing the mapped-back points with K equals
// normalizing the downscaled points with K rescaled by that rule.
#pragma once
#include <opencv2/core.hpp>
#include <string>

#include "host/data/sift_matching.h"

namespace oanet {

struct ImageKeypoints {
  ImageFeatures features;  // points in original pixels
  cv::Size size;           // the original image
  double scale = 1;        // s: SIFT ran on the image resized by s (≤ 1)
};

// |max_size| > 0: the longer side is downscaled to at most |max_size| pixels; 0: full size.
// |name| is used in errors.
ImageKeypoints sift_keypoints(const cv::Mat& image, const SiftOptions& sift, int max_size,
                              const std::string& name);

}  // namespace oanet
