// A matched pair with ground truth as the published test protocol's input (host/eval): the
// network's input coordinates labelled by episym under the true pose, and its prediction.
#pragma once
#include <array>

#include "host/data/dataset.h"
#include "host/eval/evaluator.h"
#include "host/match/match_pipeline.h"

namespace oanet {

// |R|, |t|: T_0to1 (t of any length > 0); |index| numbers the pair in the report.
// Throws oanet::Error for a zero translation (no epipolar geometry).
Sample ground_truth_sample(const MatchResult& result, const std::array<double, 9>& R,
                           const std::array<double, 3>& t, std::int64_t index);

PairPrediction prediction_of(const MatchResult& result);

}  // namespace oanet
