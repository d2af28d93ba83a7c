// Features and matches as the published dump makes them (dump_match/extract_feature.py and
// feature_match.py, §5.1): OpenCV SIFT with 2000 features and contrast threshold 1e-5 on the
// image as read by imread (colour; SIFT converts to grey), every keypoint of image 1 matched to
// its nearest neighbour in image 2 by L2 descriptor distance, ratio = d1/d2 and the mutual check,
// with no filtering.
#pragma once
#include <algorithm>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/error.h"
#include "host/data/image_file.h"

namespace oanet {

// A pair that has too few keypoints or matches to estimate geometry from (a blank or unrelated
// image): an input error, but one that `oanet match --pairs` reports per pair and skips.
class TooFewMatches : public Error {
 public:
  using Error::Error;
};

struct SiftOptions {
  int features = 2000;
  int octave_layers = 3;             // OpenCV default
  double contrast_threshold = 1e-5;  // published: so low that ~2000 keypoints are always found
  // Downscale (INTER_AREA) so that the longer side is at most this many pixels before detection;
  // 0: never. Keypoints are mapped back to the original pixels (pixel_scaling.h).
  int max_size = 0;
  // Images larger than this are refused before they are decoded (host/data/image_file.h).
  std::uint64_t max_pixels = kDefaultMaxPixels;
};

struct ImageFeatures {
  std::vector<cv::Point2f> points;  // N keypoint positions, pixels (pixel centres at integers)
  cv::Mat descriptors;              // N×128 CV_32F, plain SIFT
};

// cv::imread in colour, after check_image_file (host/data/image_file.h). Errors name the path: a
// missing or non-regular file, a corrupt or truncated one, one beyond |max_pixels|, or one OpenCV
// cannot decode.
cv::Mat load_image(const std::string& path, std::uint64_t max_pixels = kDefaultMaxPixels);

// Keypoints are in |image|'s own pixels, whatever options.max_size does. |name| is used in errors
// (an image with too few keypoints to match: TooFewMatches).
ImageFeatures extract_sift(const cv::Mat& image, const SiftOptions& options,
                           const std::string& name);

struct NearestMatches {
  std::vector<int> nearest;   // N1: index into image 2's keypoints
  std::vector<float> ratio;   // N1: d(1st) / max(d(2nd), 1e-10)
  std::vector<float> mutual;  // N1: 1 if image 2's nearest neighbour in image 1 is this point
};

// Brute-force L2 matching from image 1 to image 2 (and back, for the mutual check). Image 2 needs
// at least 2 keypoints (for the ratio).
NearestMatches match_nearest(const ImageFeatures& image1, const ImageFeatures& image2);

// The published ratio: the distance to the nearest descriptor over that to the second nearest.
inline float nearest_ratio(float nearest, float second) {
  return nearest / std::max(second, 1e-10f);
}

struct MatchSideChannels {
  std::vector<float> ratio;   // per match
  std::vector<float> mutual;  // per match, 1 or 0
};

// The ratio and mutual flag of given matches (i, j) from image 1 to image 2 (matches made by
// another matcher, e.g. COLMAP's), by match_nearest's definitions generalised to any j:
// ratio = d(i, j) / d(i, k), k the nearest descriptor of image 2 other than j; mutual = 1 when j
// is i's nearest neighbour and i is j's. For j = i's nearest neighbour both are match_nearest's
// values. |descriptors1|, |descriptors2|: one row per keypoint, any type cv::BFMatcher takes
// (converted to CV_32F); image 2 needs at least 2 rows. Only the matched rows are searched.
MatchSideChannels match_side_channels(const cv::Mat& descriptors1, const cv::Mat& descriptors2,
                                      const std::vector<std::array<int, 2>>& matches);

}  // namespace oanet
