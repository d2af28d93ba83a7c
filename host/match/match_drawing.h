// `oanet match --draw`: the two images side by side (top-aligned, a white gap between), the kept
// matches (logit > 0) as lines coloured by weight (red at 0, yellow, green at 1), the rejected
// ones hidden or, with |rejected|, faint grey. Pictures wider than |max_width| are scaled down
// as a whole. Of more than |max_lines| kept matches, max_lines are drawn, spread over image 0
// (lines_to_draw), and the legend says how many were left out.
#pragma once
#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "host/match/match_pipeline.h"

namespace oanet {

struct DrawOptions {
  bool rejected = false;  // also draw the rejected matches (faint)
  int max_width = 1600;   // pixels
  int max_lines = 300;    // kept matches drawn at most; hundreds more hide the picture
};

struct DrawingSummary {
  std::size_t kept = 0, drawn = 0;  // kept matches, and those drawn
  std::size_t left_out() const { return kept - drawn; }
};

// Which kept matches (indices into result.used) are drawn: all of them up to |max_lines|; beyond,
// |max_lines| spread over image 0 (|size0|): a grid of about max_lines cells, the most confident
// match of every cell first, then the second of every cell, and so on (within a round, by weight).
std::vector<std::size_t> lines_to_draw(const MatchResult& result, const cv::Size& size0,
                                       int max_lines);

inline constexpr int kDrawingGap = 8;  // pixels between the two images, before scaling

// The picture's size for images of |size0| and |size1|.
cv::Size match_drawing_size(const cv::Size& size0, const cv::Size& size1,
                            const DrawOptions& options);

// Writes the PNG to |path| atomically. |image0|, |image1|: the images as read (colour).
DrawingSummary write_match_drawing(const cv::Mat& image0, const cv::Mat& image1,
                                   const MatchResult& result, const DrawOptions& options,
                                   const std::string& path);

}  // namespace oanet
