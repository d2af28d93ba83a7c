#include "host/match/pose_check.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "base/error.h"
#include "host/eval/pose_estimation.h"

namespace oanet {
namespace {

// The median distance in pixels between the two keypoints of the used matches.
double median_motion(const MatchResult& r) {
  std::vector<double> moved;
  for (int used : r.used) {
    const auto m = static_cast<std::size_t>(used);
    const cv::Point2f& a = r.putative.keypoints0[static_cast<std::size_t>(r.putative.index0[m])];
    const cv::Point2f& b = r.putative.keypoints1[static_cast<std::size_t>(r.putative.index1[m])];
    moved.push_back(std::hypot(double{b.x} - a.x, double{b.y} - a.y));
  }
  if (moved.empty()) return 0.0;
  std::nth_element(moved.begin(), moved.begin() + moved.size() / 2, moved.end());
  return moved[moved.size() / 2];
}

}  // namespace

std::string pose_failure(const MatchResult& r) {
  const double motion = median_motion(r);
  if (motion < kStillPixels)
    return detail::concat("no motion: the median match moves ", motion,
                          " pixels (identical "
                          "images?), so the relative pose is undefined");
  if (r.pose.used < kMinPosePoints)
    return detail::concat("only ", r.pose.used, " correspondences reached the pose estimator (",
                          kMinPosePoints, " needed)");
  if (r.pose.inliers < kMinPosePoints)
    return detail::concat("only ", r.pose.inliers, " of ", r.pose.used,
                          " correspondences lie in front of both cameras (", kMinPosePoints,
                          " needed): the intrinsics or the matches are wrong");
  return r.pose.ok ? "" : "the pose was not recovered";
}

}  // namespace oanet
