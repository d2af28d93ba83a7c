// When the pose `oanet match` and oanet::Matcher recover is not one: the images show no motion
// (identical images: every match at the same pixel, E undefined), or fewer than kMinPosePoints
// correspondences lie in front of both cameras (recoverPose returned R and t that its own test
// rejects: all points behind a camera). Such a pose was reported as ok with 0 inliers and a 180°
// rotation; it is now ok: false with the reason, in the text summary, the JSON and the API. The
// published evaluation (host/eval) keeps its own rule, so its figures are unchanged.
#pragma once
#include <string>

#include "host/match/match_pipeline.h"

namespace oanet {

// Matches whose two keypoints are closer than this many pixels did not move.
inline constexpr double kStillPixels = 0.5;

// Why |r|'s pose is not to be trusted, or "" when it is (|r| calibrated, its pose estimated).
std::string pose_failure(const MatchResult& r);

}  // namespace oanet
