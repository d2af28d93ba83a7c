// host/match/pose_check.h on hand-made results: no motion, too few points for the estimator, and
// too few (or no) points in front of both cameras are each ok: false with the reason; a pose with
// enough cheirality inliers is trusted.
#include <gtest/gtest.h>

#include <string>

#include "host/match/pose_check.h"

namespace oanet {
namespace {

// |n| used matches, each keypoint moved by |pixels|, and a pose over |used| points with |inliers|.
MatchResult result(int n, float pixels, std::int64_t used, std::int64_t inliers) {
  MatchResult r;
  for (int i = 0; i < n; ++i) {
    r.putative.keypoints0.push_back({float(i), float(2 * i)});
    r.putative.keypoints1.push_back({float(i) + pixels, float(2 * i)});
    r.putative.index0.push_back(i);
    r.putative.index1.push_back(i);
    r.used.push_back(i);
  }
  r.calibrated = true;
  r.pose.ok = true;
  r.pose.used = used;
  r.pose.inliers = inliers;
  return r;
}

void expect_reason(const MatchResult& r, const std::string& part) {
  const std::string reason = pose_failure(r);
  EXPECT_NE(reason.find(part), std::string::npos) << "'" << reason << "' lacks '" << part << "'";
}

TEST(PoseCheck, IdenticalImagesHaveNoMotion) {
  expect_reason(result(50, 0.0f, 50, 50), "no motion");
}

TEST(PoseCheck, PointsBehindACameraAreNoPose) {
  expect_reason(result(50, 3.0f, 50, 0), "only 0 of 50 correspondences lie in front of both");
  expect_reason(result(50, 3.0f, 50, 4), "only 4 of 50");
}

TEST(PoseCheck, TooFewPointsForTheEstimator) {
  MatchResult r = result(50, 3.0f, 4, 0);
  r.pose.ok = false;
  expect_reason(r, "only 4 correspondences reached the pose estimator");
}

TEST(PoseCheck, AMovingPairWithEnoughInliersIsTrusted) {
  EXPECT_EQ(pose_failure(result(50, 3.0f, 50, 5)), "");
}

}  // namespace
}  // namespace oanet
