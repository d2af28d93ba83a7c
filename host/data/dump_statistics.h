// The statistics of a dump that decide whether synthetic pairs resemble real SIFT matches
// (`oanet stats`; docs/data.md, "Synthetic against real"): how many matches are wrong, what the
// ratio and mutual side channels say about right and wrong ones, how far true matches lie from
// their epipolar lines in pixels, and the geometry of the pairs (rotation, field of view, motion,
// depth against baseline).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/data/pair_record.h"

namespace oanet {

struct Quantiles {  // numpy's linear interpolation; NaN for no values
  double p10 = 0, p50 = 0, p90 = 0;
};
Quantiles quantiles_of(std::vector<double> values);

struct DumpStatistics {
  std::int64_t pairs = 0;
  Quantiles points;                          // N per pair
  Quantiles outlier_ratio;                   // per pair: share with ys ≥ the inlier threshold
  Quantiles outlier_ratio_after_ratio_test;  // per pair, among ratio < the ratio threshold
  Quantiles ratio_inliers, ratio_outliers;   // pooled over the correspondences
  double inliers_passing_ratio_test = 0, outliers_passing_ratio_test = 0;  // shares
  double mutual_inliers = 0, mutual_outliers = 0;                          // shares mutual
  // Pooled over the inliers: sqrt(d1² + d2²), d the pixel distances to the epipolar lines of the
  // true F (the dump's episym, in pixels), and the Sampson distance, |p2ᵀFp1| over the gradient's
  // norm, whose RMS is the per-coordinate keypoint noise for true matches.
  Quantiles inlier_epipolar_px, inlier_sampson_px;
  // The Sampson distance of the inliers that pass the ratio test: mostly true matches, so that
  // it measures the GT and not the label band, whose width in pixels grows with the focal length
  // (33 px of symmetric distance at f = 3,300: wrong matches inside it make inlier_sampson_px's
  // median 2.3 px on the Middlebury dino, whose GT is good to 0.3 px). The pose check of data.
  Quantiles inlier_sampson_px_ratio_test;
  Quantiles rotation_deg;    // per pair: the angle of R
  Quantiles forward_motion;  // per pair: |z| of camera 2's unit centre in camera 1's frame
  Quantiles fov_deg;         // per image: 2 atan(max(cx, cy) + 0.5) / f), the longer side
  // Per pair, over the inliers triangulated in front of both cameras: their median depth in
  // camera 1 in units of the baseline, and the spread of depths (their 90th / 10th percentile).
  Quantiles depth_over_baseline, depth_spread;
};

// Accumulates pairs one at a time, so that a large dump is never held whole.
class DumpStatisticsAccumulator {
 public:
  // |inlier_threshold|: ys below it (compared in float32, as training does) is an inlier;
  // |ratio_threshold|: the ratio test keeps ratio below it (float32).
  DumpStatisticsAccumulator(double inlier_threshold, double ratio_threshold);
  void add(const PairRecord& pair);
  DumpStatistics result() const;

 private:
  float inlier_threshold_, ratio_threshold_;
  std::vector<double> points_, outlier_ratio_, outlier_ratio_after_test_;
  std::vector<double> ratio_in_, ratio_out_, epipolar_px_, sampson_px_, sampson_test_px_;
  std::vector<double> rotation_, forward_, fov_, depth_, spread_;
  double mutual_in_ = 0, mutual_out_ = 0, passing_in_ = 0, passing_out_ = 0;
};

// The statistics of the first |max_pairs| pairs of the dump at |path| (0: all).
DumpStatistics dump_statistics(const std::string& path, double inlier_threshold,
                               double ratio_threshold, std::int64_t max_pairs);

}  // namespace oanet
