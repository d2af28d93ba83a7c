// Which of a pair's matches RANSAC and the inlier classification take, from the network's logits
// and the dump's ratio test. The published protocol thresholds the logits at 0: an inlier is
// logit > 0, and RANSAC runs on logit ≥ max(0, min logit), which is the set logit ≥ 0 (when every
// logit is positive, both are every match). `oanet eval --logit-threshold T` moves the 0 to T.
#pragma once
#include <vector>

namespace oanet {

inline constexpr double kPublishedLogitThreshold = 0;

// logit ≥ |threshold| per match: what RANSAC runs on (the published tie rule, ≥).
std::vector<bool> ransac_selection(const std::vector<double>& logits, double threshold);

// Clears the matches of |selection| whose ratio fails the ratio test: ratio < |ratio_threshold|
// passes, compared in float32 as the loader's --use_ratio 1 filter compares. Throws oanet::Error
// when the sizes differ.
void apply_ratio_test(std::vector<bool>& selection, const std::vector<float>& ratios,
                      double ratio_threshold);

}  // namespace oanet
