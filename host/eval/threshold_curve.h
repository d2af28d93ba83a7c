// The logit-threshold curve of an evaluation (oanet eval --pr-curve): at each threshold t of a
// grid, over every pair, the inlier classification of {logit > t} against the labels and RANSAC's
// pose accuracy on {logit ≥ t} (match_selection.h) and on its ratio-test survivors. A threshold
// for RANSAC is chosen on it on a validation dump, never on the evaluation scenes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/eval/metrics.h"
#include "host/eval/pose_error.h"

namespace oanet {

// One pair at one threshold.
struct PairThresholdResult {
  Classification classification;
  PoseError ransac, ratio_ransac;
  std::int64_t ransac_matches = 0, ratio_ransac_matches = 0;  // that entered RANSAC
};

// One threshold over every pair.
struct ThresholdPoint {
  double threshold = 0;
  double precision = 0, recall = 0, f_score = 0;  // means over pairs, as EvalReport's
  std::int64_t pairs_without_predictions = 0;     // precision 0 there (metrics.h)
  double ransac_matches = 0, ratio_ransac_matches = 0;  // means over pairs
  PoseAccuracy ransac, ratio_ransac;
};

// -4 … 4 in steps of 0.5 (0 among them), and |also| where it is none of them; ascending.
std::vector<double> curve_thresholds(double also);

// The point of |threshold| from every pair's result at it.
ThresholdPoint summarize_threshold(double threshold, const std::vector<PairThresholdResult>& pairs);

// One row a threshold, ascending; fractions (not percent), full precision. Columns: threshold,
// precision, recall, f_score, pairs_without_predictions, ransac_matches, ransac_map5/10/20,
// ratio_ransac_matches, ratio_ransac_map5/10/20.
std::string threshold_curve_csv(const std::vector<ThresholdPoint>& curve);
// Writes threshold_curve_csv to |path| atomically (base/atomic_file.h).
void write_threshold_curve_csv(const std::vector<ThresholdPoint>& curve, const std::string& path);

// The curve as a text table, percent.
std::string format_threshold_curve(const std::vector<ThresholdPoint>& curve);

}  // namespace oanet
