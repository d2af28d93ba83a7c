// The putative correspondences of a pair, before the network: every keypoint of both images and,
// per match, which keypoints it joins with its ratio and mutual flag (what use_ratio/use_mutual
// filter on or feed as side channels).
#pragma once
#include <opencv2/core.hpp>
#include <vector>

#include "host/data/sift_matching.h"

namespace oanet {

struct PutativeMatches {
  std::vector<cv::Point2f> keypoints0, keypoints1;  // pixels of the original images
  std::vector<int> index0, index1;                  // M matches: keypoints0[index0[m]] ↔ …
  std::vector<float> ratio;                         // M, or empty when not known
  std::vector<float> mutual;                        // M (1 or 0), or empty when not known

  std::size_t size() const { return index0.size(); }
};

// Every keypoint of image 0 to its nearest neighbour in image 1, with ratio and mutual, as the
// published dump (host/data/sift_matching.h). Needs at least 2 keypoints in image 1.
PutativeMatches nearest_neighbour_matches(const ImageFeatures& image0,
                                          const ImageFeatures& image1);

// Throws oanet::Error naming |where| and the field when an index is out of range, the lists
// differ in length or a coordinate is not finite.
void check_putative_matches(const PutativeMatches& matches, const std::string& where);

}  // namespace oanet
