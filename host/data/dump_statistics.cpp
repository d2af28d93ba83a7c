#include "host/data/dump_statistics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>

#include "host/core/hdf5_file.h"
#include "host/data/dump_file.h"

namespace oanet {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kDegrees = 180 / std::numbers::pi;

double share(double count, double total) {
  return total > 0 ? count / total : std::numeric_limits<double>::quiet_NaN();
}

Matrix3d intrinsics(const std::array<float, 2>& f, float cx, float cy) {
  Matrix3d K;
  K << f[0], 0, cx, 0, f[1], cy, 0, 0, 1;
  return K;
}

// Depth in camera 1 (units of the unit baseline |t|) of the point both rays see, by least squares
// on z1 R d1 + t = z2 d2; NaN where the rays are parallel or the point is behind a camera.
double triangulated_depth(const Matrix3d& R, const Vector3d& t, const Vector3d& d1,
                          const Vector3d& d2) {
  const Vector3d a = R * d1, b = -d2;
  const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b);
  const double det = aa * bb - ab * ab;
  if (!(det > 1e-10 * aa * bb)) return std::numeric_limits<double>::quiet_NaN();
  const double z1 = (-a.dot(t) * bb + ab * b.dot(t)) / det;
  const double z2 = (-b.dot(t) * aa + ab * a.dot(t)) / det;
  return z1 > 0 && z2 > 0 ? z1 : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

Quantiles quantiles_of(std::vector<double> values) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  if (values.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, nan};
  }
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  return {at(0.1), at(0.5), at(0.9)};
}

DumpStatisticsAccumulator::DumpStatisticsAccumulator(double inlier_threshold,
                                                     double ratio_threshold)
    : inlier_threshold_(static_cast<float>(inlier_threshold)),
      ratio_threshold_(static_cast<float>(ratio_threshold)) {}

void DumpStatisticsAccumulator::add(const PairRecord& pair) {
  Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = pair.R[static_cast<std::size_t>(i)];
  const Vector3d t = Vector3d(pair.t[0], pair.t[1], pair.t[2]).normalized();
  Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Matrix3d K1 = intrinsics(pair.f1, pair.cx1, pair.cy1);
  const Matrix3d K2 = intrinsics(pair.f2, pair.cx2, pair.cy2);
  const Matrix3d F = K2.inverse().transpose() * tx * R * K1.inverse();

  std::int64_t outliers = 0, passing = 0, passing_outliers = 0;
  std::vector<double> depths;
  for (std::int64_t i = 0; i < pair.points; ++i) {
    const float* x = &pair.xs[static_cast<std::size_t>(4 * i)];
    const std::size_t k = static_cast<std::size_t>(i);
    const bool inlier = pair.ys[k] < inlier_threshold_;
    const bool passes = pair.ratios[k] < ratio_threshold_;
    const bool mutual = pair.mutuals[k] > 0.5f;
    outliers += !inlier;
    passing += passes;
    passing_outliers += passes && !inlier;
    (inlier ? ratio_in_ : ratio_out_).push_back(pair.ratios[k]);
    (inlier ? mutual_in_ : mutual_out_) += mutual;
    (inlier ? passing_in_ : passing_out_) += passes;
    if (!inlier) continue;
    const Vector3d d1(x[0], x[1], 1), d2(x[2], x[3], 1);
    const Vector3d p1 = K1 * d1, p2 = K2 * d2;
    const Vector3d l2 = F * p1, l1 = F.transpose() * p2;
    const double e = std::abs(p2.dot(l2));
    const double n1 = l1.head<2>().squaredNorm(), n2 = l2.head<2>().squaredNorm();
    epipolar_px_.push_back(e * std::sqrt(1 / n1 + 1 / n2));
    sampson_px_.push_back(e / std::sqrt(n1 + n2));
    if (passes) sampson_test_px_.push_back(sampson_px_.back());
    depths.push_back(triangulated_depth(R, t, d1, d2));
  }
  const double n = static_cast<double>(pair.points);
  points_.push_back(n);
  outlier_ratio_.push_back(static_cast<double>(outliers) / n);
  outlier_ratio_after_test_.push_back(
      share(static_cast<double>(passing_outliers), static_cast<double>(passing)));
  rotation_.push_back(std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)) * kDegrees);
  forward_.push_back(std::abs((-R.transpose() * t).normalized().z()));
  for (const auto& [f, cx, cy] :
       {std::tuple{pair.f1, pair.cx1, pair.cy1}, std::tuple{pair.f2, pair.cx2, pair.cy2}})
    fov_.push_back(2 * std::atan(std::max((cx + 0.5) / f[0], (cy + 0.5) / f[1])) * kDegrees);
  const Quantiles d = quantiles_of(depths);
  depth_.push_back(d.p50);
  spread_.push_back(d.p90 / d.p10);
}

DumpStatistics DumpStatisticsAccumulator::result() const {
  DumpStatistics s;
  s.pairs = static_cast<std::int64_t>(points_.size());
  s.points = quantiles_of(points_);
  s.outlier_ratio = quantiles_of(outlier_ratio_);
  s.outlier_ratio_after_ratio_test = quantiles_of(outlier_ratio_after_test_);
  s.ratio_inliers = quantiles_of(ratio_in_);
  s.ratio_outliers = quantiles_of(ratio_out_);
  const double n_in = static_cast<double>(ratio_in_.size());
  const double n_out = static_cast<double>(ratio_out_.size());
  s.inliers_passing_ratio_test = share(passing_in_, n_in);
  s.outliers_passing_ratio_test = share(passing_out_, n_out);
  s.mutual_inliers = share(mutual_in_, n_in);
  s.mutual_outliers = share(mutual_out_, n_out);
  s.inlier_epipolar_px = quantiles_of(epipolar_px_);
  s.inlier_sampson_px = quantiles_of(sampson_px_);
  s.inlier_sampson_px_ratio_test = quantiles_of(sampson_test_px_);
  s.rotation_deg = quantiles_of(rotation_);
  s.forward_motion = quantiles_of(forward_);
  s.fov_deg = quantiles_of(fov_);
  s.depth_over_baseline = quantiles_of(depth_);
  s.depth_spread = quantiles_of(spread_);
  return s;
}

DumpStatistics dump_statistics(const std::string& path, double inlier_threshold,
                               double ratio_threshold, std::int64_t max_pairs) {
  const Hdf5File file(path, Hdf5File::Mode::kRead);
  const std::int64_t total = dump_pair_count(file);
  const std::int64_t n = max_pairs > 0 ? std::min(max_pairs, total) : total;
  DumpStatisticsAccumulator accumulator(inlier_threshold, ratio_threshold);
  for (std::int64_t i = 0; i < n; ++i) accumulator.add(read_pair_record(file, i));
  return accumulator.result();
}

}  // namespace oanet
