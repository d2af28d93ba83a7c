// `oanet match --draw`: the two images side by side (top-aligned, a white gap between), the kept
// matches (logit > 0) as lines coloured by weight (red at 0, yellow, green at 1), the rejected
// ones hidden or, with |rejected|, faint grey. Pictures wider than |max_width| are scaled down
// as a whole.
#pragma once
#include <opencv2/core.hpp>
#include <string>

#include "host/match/match_pipeline.h"

namespace oanet {

struct DrawOptions {
  bool rejected = false;  // also draw the rejected matches (faint)
  int max_width = 1600;   // pixels
};

inline constexpr int kDrawingGap = 8;  // pixels between the two images, before scaling

// The picture's size for images of |size0| and |size1|.
cv::Size match_drawing_size(const cv::Size& size0, const cv::Size& size1,
                            const DrawOptions& options);

// Writes the PNG to |path| atomically. |image0|, |image1|: the images as read (colour).
void write_match_drawing(const cv::Mat& image0, const cv::Mat& image1, const MatchResult& result,
                         const DrawOptions& options, const std::string& path);

}  // namespace oanet
