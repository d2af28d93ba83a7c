#include "host/eval/fundamental_error.h"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

#include "base/error.h"
#include "host/data/pose_labels.h"
#include "host/eval/match_selection.h"
#include "host/eval/metrics.h"
#include "host/eval/pose_estimation.h"
#include "host/geometry/episym.h"
#include "host/geometry/fundamental.h"

namespace oanet {
namespace {

const PairIntrinsics& intrinsics_of(const Sample& pair) {
  OANET_CHECK(pair.intrinsics.has_value(), "pair ", pair.index,
              ": no valid intrinsics (f1s, f2s, cx/cy): the F in pixels cannot be measured");
  return *pair.intrinsics;
}

bool usable(const Matrix3x3& F) {
  bool nonzero = false;
  for (double v : F) {
    if (!std::isfinite(v)) return false;
    nonzero = nonzero || v != 0.0;
  }
  return nonzero;
}

}  // namespace

std::vector<double> pixel_points(const Sample& pair) {
  const PairIntrinsics& K = intrinsics_of(pair);
  std::vector<double> out(pair.xs.size());
  for (std::size_t i = 0; i + 3 < pair.xs.size(); i += 4) {
    const double x1 = pair.xs[i], y1 = pair.xs[i + 1], x2 = pair.xs[i + 2], y2 = pair.xs[i + 3];
    const auto a = pair.frames ? unmap_point(pair.frames->T1, x1, y1) : map_point(K.K1, x1, y1);
    const auto b = pair.frames ? unmap_point(pair.frames->T2, x2, y2) : map_point(K.K2, x2, y2);
    out[i] = a[0];
    out[i + 1] = a[1];
    out[i + 2] = b[0];
    out[i + 3] = b[1];
  }
  return out;
}

std::vector<double> symmetric_epipolar_distances(const Matrix3x3& F,
                                                 const std::vector<double>& pixels) {
  const auto n = static_cast<std::int64_t>(pixels.size() / 4);
  std::vector<double> d(static_cast<std::size_t>(n));
  episym<double>(pixels.data(), F.data(), n, d.data(), 0.0);
  // 0·∞ is NaN: a point at an epipole, whose line is undefined.
  for (double& v : d) v = std::isnan(v) ? std::numeric_limits<double>::infinity() : std::sqrt(v);
  return d;
}

std::optional<Matrix3x3> ransac_fundamental(const std::vector<double>& pixels,
                                            const std::vector<bool>& mask) {
  const std::size_t n = pixels.size() / 4;
  OANET_CHECK(mask.empty() || mask.size() == n, "F-RANSAC: a mask of ", mask.size(), " for ", n,
              " correspondences");
  std::vector<cv::Point2d> p1, p2;
  for (std::size_t i = 0; i < n; ++i) {
    if (!mask.empty() && !mask[i]) continue;
    p1.emplace_back(pixels[4 * i], pixels[4 * i + 1]);
    p2.emplace_back(pixels[4 * i + 2], pixels[4 * i + 3]);
  }
  if (static_cast<std::int64_t>(p1.size()) < kMinFundamentalPoints) return std::nullopt;
  const cv::Mat F =
      cv::findFundamentalMat(p1, p2, cv::FM_RANSAC, kFundamentalRansacThreshold,
                             kFundamentalRansacConfidence, kRansacIterations, cv::noArray());
  if (F.rows != 3 || F.cols != 3) return std::nullopt;
  Matrix3x3 out{};
  for (int k = 0; k < 9; ++k) out[k] = F.at<double>(k / 3, k % 3);
  return out;
}

Matrix3x3 ground_truth_fundamental(const Sample& pair) {
  const PairIntrinsics& K = intrinsics_of(pair);
  std::array<double, 9> R{};
  for (int k = 0; k < 9; ++k) R[k] = pair.R[k];
  return fundamental_from_essential(unit_essential(R, {pair.t[0], pair.t[1], pair.t[2]}), K.K1,
                                    K.K2);
}

Matrix3x3 network_fundamental(const Sample& pair, const std::array<double, 9>& e) {
  const PairIntrinsics& K = intrinsics_of(pair);
  return pair.frames ? denormalize_fundamental(e, pair.frames->T1, pair.frames->T2)
                     : fundamental_from_essential(e, K.K1, K.K2);
}

EpipolarError epipolar_error(const std::optional<Matrix3x3>& F, const std::vector<double>& pixels,
                             const Sample& pair, double geod_th) {
  EpipolarError e;
  if (!F || !usable(*F)) return e;
  e.has_f = true;
  const std::vector<double> d = symmetric_epipolar_distances(*F, pixels);
  std::vector<double> inliers;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (is_ground_truth_inlier(pair.ys[i], geod_th)) inliers.push_back(d[i]);
  e.median_px = median_value(inliers);
  return e;
}

PairFundamental evaluate_fundamental(const Sample& pair, const std::vector<double>* logits,
                                     const std::array<double, 9>* e, double geod_th,
                                     double logit_threshold, double ratio_threshold) {
  OANET_CHECK((logits == nullptr) == (e == nullptr), "pair ", pair.index,
              ": the network's F needs its logits and its E/F");
  const std::vector<double> pixels = pixel_points(pair);
  OANET_CHECK(pair.ys.size() == pixels.size() / 4, "pair ", pair.index, ": ", pair.ys.size(),
              " labels for ", pixels.size() / 4, " correspondences");
  PairFundamental r;
  for (float y : pair.ys) r.inliers += is_ground_truth_inlier(y, geod_th);
  r.ground_truth = epipolar_error(ground_truth_fundamental(pair), pixels, pair, geod_th);
  std::vector<bool> passes(pair.ys.size(), true);
  apply_ratio_test(passes, pair.ratios, ratio_threshold);
  r.ratio_ransac = epipolar_error(ransac_fundamental(pixels, passes), pixels, pair, geod_th);
  r.ransac = epipolar_error(ransac_fundamental(pixels, {}), pixels, pair, geod_th);
  if (logits) {
    r.network = epipolar_error(network_fundamental(pair, *e), pixels, pair, geod_th);
    const std::vector<bool> selection = ransac_selection(*logits, logit_threshold);
    r.network_ransac = epipolar_error(ransac_fundamental(pixels, selection), pixels, pair, geod_th);
  }
  return r;
}

}  // namespace oanet
