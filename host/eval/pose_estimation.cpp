#include "host/eval/pose_estimation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/calib3d.hpp>

#include "base/error.h"
#include "base/option_error.h"

namespace oanet {
namespace {

// The selected correspondences as two N'×2 CV_64F matrices (the published code uses float64).
void gather(const std::vector<double>& xs, const std::vector<bool>& mask, cv::Mat& p1,
            cv::Mat& p2) {
  const std::size_t n = xs.size() / 4;
  std::vector<double> a, b;  // N'×2 each
  for (std::size_t i = 0; i < n; ++i) {
    if (!mask.empty() && !mask[i]) continue;
    a.insert(a.end(), {xs[4 * i], xs[4 * i + 1]});
    b.insert(b.end(), {xs[4 * i + 2], xs[4 * i + 3]});
  }
  const int rows = static_cast<int>(a.size() / 2);
  p1 = cv::Mat(rows, 2, CV_64F, a.data()).clone();
  p2 = cv::Mat(rows, 2, CV_64F, b.data()).clone();
}

PoseEstimate to_estimate(const cv::Mat& R, const cv::Mat& t, int inliers, int used) {
  PoseEstimate e;
  e.ok = true;
  for (int i = 0; i < 9; ++i) e.R[i] = R.at<double>(i / 3, i % 3);
  for (int i = 0; i < 3; ++i) e.t[i] = t.at<double>(i, 0);
  e.inliers = inliers;
  e.used = used;
  return e;
}

void check_sizes(const std::vector<double>& xs, std::size_t n) {
  OANET_CHECK(xs.size() == 4 * n, "pose estimation: ", xs.size() / 4, " correspondences but ", n,
              " logits");
}

}  // namespace

PoseEstimate pose_from_network_essential(const std::vector<double>& xs,
                                         const std::vector<double>& logits,
                                         const std::array<double, 9>& E) {
  check_sizes(xs, logits.size());
  const std::size_t n = logits.size();
  PoseEstimate failed;
  if (n < 2) return failed;  // the (num_top + 1)-th largest logit does not exist
  const std::size_t num_top = std::max<std::size_t>(1, n / 10);
  std::vector<double> sorted = logits;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(num_top),
                   sorted.end(), std::greater<double>());
  const double threshold = sorted[num_top];
  std::vector<bool> mask(n);
  for (std::size_t i = 0; i < n; ++i) mask[i] = logits[i] >= threshold;
  cv::Mat p1, p2;
  gather(xs, mask, p1, p2);
  failed.used = p1.rows;
  if (p1.rows < kMinPosePoints) return failed;
  const cv::Mat e(3, 3, CV_64F, const_cast<double*>(E.data()));
  cv::Mat R, t;
  const int inliers = cv::recoverPose(e, p1, p2, R, t, 1.0, cv::Point2d(0, 0));
  return to_estimate(R, t, inliers, p1.rows);
}

void RansacOptions::validate() const {
  if (!(std::isfinite(threshold) && threshold > 0))
    throw OptionError("ransac_threshold",
                      detail::concat("the RANSAC threshold is ", threshold,
                                     ": it must be positive and finite (normalized image units; "
                                     "the published ",
                                     kRansacThreshold, ")"));
  if (!(probability > 0 && probability < 1))
    throw OptionError("ransac_probability",
                      detail::concat("the RANSAC probability is ", probability,
                                     ": it must lie strictly between 0 and 1 (the published ",
                                     kRansacProbability, ")"));
  if (!(iterations >= 1 && iterations <= kMaxRansacIterations))
    throw OptionError(
        "ransac_iterations",
        detail::concat("the RANSAC iterations are ", iterations, ": give 1 to ",
                       kMaxRansacIterations, " (the published ", kRansacIterations, ")"));
}

RansacPose ransac_pose(const std::vector<double>& xs, const std::vector<bool>& mask,
                       const RansacOptions& options) {
  options.validate();
  cv::Mat p1, p2;
  gather(xs, mask, p1, p2);
  RansacPose best;
  best.pose.used = p1.rows;
  best.inliers.assign(xs.size() / 4, false);
  if (p1.rows < kMinPosePoints) return best;
  cv::Mat ransac_mask;  // N'×1 uint8
  const cv::Mat E =
      cv::findEssentialMat(p1, p2, 1.0, cv::Point2d(0, 0), cv::RANSAC, options.probability,
                           options.threshold, options.iterations, ransac_mask);
  if (E.empty()) return best;
  for (int k = 0; k + 3 <= E.rows; k += 3) {
    // recoverPose overwrites its mask with the cheirality mask: each candidate gets its own copy
    // of the RANSAC mask, as in the published code.
    cv::Mat candidate_mask = ransac_mask.clone(), R, t;
    const int inliers =
        cv::recoverPose(E.rowRange(k, k + 3), p1, p2, R, t, 1.0, cv::Point2d(0, 0), candidate_mask);
    if (inliers <= best.pose.inliers) continue;
    best.pose = to_estimate(R, t, inliers, p1.rows);
    for (int i = 0; i < 9; ++i) best.E[i] = E.at<double>(k + i / 3, i % 3);
  }
  for (std::size_t i = 0, row = 0; i < best.inliers.size(); ++i) {
    if (!mask.empty() && !mask[i]) continue;
    best.inliers[i] = ransac_mask.at<unsigned char>(static_cast<int>(row++)) != 0;
  }
  return best;
}

PoseEstimate pose_from_ransac(const std::vector<double>& xs, const std::vector<bool>& mask) {
  return ransac_pose(xs, mask, RansacOptions{}).pose;
}

PoseEstimate pose_from_ransac_on_inliers(const std::vector<double>& xs,
                                         const std::vector<double>& logits,
                                         double logit_threshold) {
  check_sizes(xs, logits.size());
  if (logits.empty()) return PoseEstimate{};
  return pose_from_ransac(xs, ransac_selection(logits, logit_threshold));
}

}  // namespace oanet
