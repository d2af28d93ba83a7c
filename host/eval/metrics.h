// The summary statistics of the published evaluation (§4.3, §4.4): the approximate mAP from a
// histogram of per-pair pose errors, and precision/recall/F of the inlier classification.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "host/eval/match_selection.h"

namespace oanet {

// Histogram edges in degrees: [0,5) [5,10) [10,15) [15,20) [20,25) [25,30] (np.histogram: the
// last bin is closed; errors above 30° fall outside every bin).
inline constexpr std::array<double, 7> kAccuracyEdgesDeg = {0, 5, 10, 15, 20, 25, 30};

struct PoseAccuracy {
  std::array<double, 6> cumulative{};  // fraction of pairs below 5°, 10°, …, 30° (cumsum of bins)
  double map5 = 0;   // cumulative[0]: fraction of pairs with max(err_R, err_t) < 5°
  double map10 = 0;  // mean(cumulative[0..1])
  double map20 = 0;  // mean(cumulative[0..3])
  double median_deg = 0;
  std::int64_t pairs = 0;
};

// |errors_deg|: max(err_R, err_t) per pair, degrees. A NaN error lies in no bin (counts as a
// failure). An empty list gives all zeros (the published code would divide by zero).
PoseAccuracy pose_accuracy(const std::vector<double>& errors_deg);

// numpy's median (mean of the middle two for an even count); NaN sorts last; empty gives 0.
double median_value(std::vector<double> values);

struct Classification {
  double precision = 0;
  double recall = 0;
  double f_score = 0;
  bool no_predicted = false;  // Σ pred = 0: precision defined as 0 (published: NaN)
  bool no_inliers = false;    // Σ gt = 0: recall defined as 0 (published: NaN)
};

// ys < |geod_th|, compared in float32 as torch compares a float32 tensor with a Python scalar
// (1e-4f is not < 1e-4).
inline bool is_ground_truth_inlier(float y, double geod_th) {
  return y < static_cast<float>(geod_th);
}

// One pair: predicted inlier = logit > |logit_threshold| (published: 0), ground-truth inlier =
// is_ground_truth_inlier; F = 2PR / (P + R + 1e-15). The published code has no guard for an empty
// denominator and would give NaN (and NaN means over the whole set); we define P or R = 0 there
// and flag it.
Classification classify_pair(const std::vector<double>& logits, const std::vector<float>& ys,
                             double geod_th, double logit_threshold = kPublishedLogitThreshold);

}  // namespace oanet
