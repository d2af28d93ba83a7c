// The three pose estimators of the published evaluation (core/evaluation.py, §4.2), on
// K-normalized correspondences (focal 1, principal point (0, 0)).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "host/eval/match_selection.h"

namespace oanet {

inline constexpr double kRansacThreshold = 0.001;  // normalized-image units
inline constexpr double kRansacProbability = 0.999;
inline constexpr int kRansacIterations = 1000;  // OpenCV's default maxIters
inline constexpr int kMinPosePoints = 5;
inline constexpr int kMaxRansacIterations = 1000000;  // findEssentialMat's work is linear in it

// findEssentialMat's RANSAC settings; the defaults are the published ones.
struct RansacOptions {
  double threshold = kRansacThreshold;  // normalized-image units
  double probability = kRansacProbability;
  int iterations = kRansacIterations;
  // Throws an OptionError on the field ransac_threshold, ransac_probability or ransac_iterations
  // (MatcherOptions' names; the CLI prints its flag): the threshold must be positive and finite,
  // the probability strictly between 0 and 1, the iterations in [1, kMaxRansacIterations]; OpenCV
  // would assert, or take them as given.
  void validate() const;
};

struct PoseEstimate {
  bool ok = false;            // false: the protocol counts the pair as failed (π, π/2)
  std::array<double, 9> R{};  // row-major
  std::array<double, 3> t{};  // unit
  std::int64_t inliers = 0;   // cheirality inliers of the returned pose
  std::int64_t used = 0;      // correspondences that entered the estimator
};

// Without RANSAC (eval_nondecompose): the network's E, decomposed by recoverPose on the top 10%
// by logit: num_top = max(1, N / 10), threshold = the (num_top + 1)-th largest logit, every point
// with logit ≥ threshold (ties included). Fewer than 5 such points: not ok.
// |xs|: N×4 (x1, y1, x2, y2); |logits|: N; |E|: row-major, any scale.
PoseEstimate pose_from_network_essential(const std::vector<double>& xs,
                                         const std::vector<double>& logits,
                                         const std::array<double, 9>& E);

// With RANSAC (eval_decompose): points with logit ≥ max(0, min logit) — logit ≥ 0, or all when
// every logit is positive; at another |logit_threshold|, logit ≥ it (match_selection.h) — then
// pose_from_ransac on them.
PoseEstimate pose_from_ransac_on_inliers(const std::vector<double>& xs,
                                         const std::vector<double>& logits,
                                         double logit_threshold = kPublishedLogitThreshold);

// RANSAC on the correspondences |mask| selects (N, may be empty = all; all is the RANSAC-only
// baseline): findEssentialMat (RANSAC, threshold 0.001, prob 0.999), every stacked 3×3 candidate
// through recoverPose with the RANSAC inlier mask, keeping the candidate with strictly more
// cheirality inliers than the best so far (starting from 0).
PoseEstimate pose_from_ransac(const std::vector<double>& xs, const std::vector<bool>& mask);

// What pose_from_ransac computes, with the E it chose and RANSAC's inliers: what `oanet match
// --ransac` reports.
struct RansacPose {
  PoseEstimate pose;
  std::array<double, 9> E{};   // the winning candidate, row-major (zero when !pose.ok)
  std::vector<bool> inliers;   // N: RANSAC's epipolar inliers (false where |mask| left a point out)
};
RansacPose ransac_pose(const std::vector<double>& xs, const std::vector<bool>& mask,
                       const RansacOptions& options);

}  // namespace oanet
