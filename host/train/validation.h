// The published validation score (core/test.py valid(), oanet-implementation.md §3.6, §4): each
// pair at batch size 1 through the model in eval mode, the last stage's E decomposed without
// RANSAC (top 10% by logit, recoverPose), and the mAP@20° proxy mean(qt_acc[:4]) over the pairs.
// Optionally also the protocol's RANSAC pass on the network's inliers (logit ≥ 0), the score
// `--select map20_ransac` picks checkpoints by.
#pragma once
#include <cstdint>

#include "host/core/model_api.h"
#include "host/data/dataset.h"
#include "host/eval/evaluator.h"

namespace oanet {

struct ValidationResult {
  double map20 = 0;  // the score: mean of the cumulative accuracies below 5, 10, 15, 20°
  double map5 = 0;
  double map10 = 0;
  double precision = 0;  // of the inlier classification (logit > 0), mean over pairs
  double recall = 0;
  double f_score = 0;
  std::int64_t pairs = 0;
  bool with_ransac = false;  // the three below were computed
  double map5_ransac = 0;
  double map10_ransac = 0;
  double map20_ransac = 0;
};

// Validates on the first |max_pairs| pairs of |data| (0 = all). |geod_th| is obj_geod_th.
// |with_ransac| adds the RANSAC pass (about 10 ms a pair at N = 2000).
ValidationResult validate_model(ModelBackend& backend, const Dataset& data, double geod_th,
                                std::int64_t max_pairs, bool with_ransac = false);

// The one-pair batch of |sample| (no crop: batch size 1).
Batch single_pair_batch(const Sample& sample);

// The last stage's prediction for |pair| (batch size 1, eval mode).
PairPrediction predict_pair(ModelBackend& backend, const Sample& pair);

// The last stage's logits and E of a batch-size-1 forward.
PairPrediction last_stage_prediction(const ForwardResult& forward);

}  // namespace oanet
