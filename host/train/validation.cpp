#include "host/train/validation.h"

#include "base/error.h"

#include <algorithm>
#include <array>
#include <numbers>
#include <vector>

#include "base/error.h"
#include "host/data/batching.h"
#include "host/eval/calibrated_pair.h"
#include "host/eval/metrics.h"
#include "host/eval/pose_error.h"
#include "host/eval/pose_estimation.h"

namespace oanet {
namespace {

// max(err_R, err_t) in degrees of |estimate| against the pair's ground truth (a failed estimate
// counts as the protocol's (π, π/2)).
double pose_error_deg(const Sample& pair, const PoseEstimate& estimate) {
  PoseError error = failed_pose_error();
  if (estimate.ok) {
    std::array<double, 9> R_gt{};
    std::array<double, 3> t_gt{};
    std::copy(pair.R.begin(), pair.R.end(), R_gt.begin());
    std::copy(pair.t.begin(), pair.t.end(), t_gt.begin());
    error = pose_error(R_gt, t_gt, estimate.R, estimate.t);
  }
  return std::max(error.rotation, error.translation) * 180.0 / std::numbers::pi;
}

}  // namespace

Batch single_pair_batch(const Sample& sample) { return make_batch({sample}, 0); }

PairPrediction predict_pair(ModelBackend& backend, const Sample& pair) {
  return last_stage_prediction(backend.forward(single_pair_batch(pair), /*training=*/false));
}

PairPrediction last_stage_prediction(const ForwardResult& forward) {
  OANET_CHECK(!forward.stages.empty(), "the model returned no stage output");
  const StageOutput& last = forward.stages.back();
  PairPrediction prediction;
  prediction.logits = last.logits;
  std::copy(last.e_hat.begin(), last.e_hat.begin() + 9, prediction.e.begin());
  return prediction;
}

ValidationResult validate_model(ModelBackend& backend, const Dataset& data, double geod_th,
                                std::int64_t max_pairs, bool with_ransac) {
  const std::int64_t pairs = max_pairs > 0 ? std::min(max_pairs, data.size()) : data.size();
  std::vector<double> errors_deg, ransac_errors_deg;
  ValidationResult result;
  for (std::int64_t i = 0; i < pairs; ++i) {
    const Sample pair = data.pair(i);
    PairPrediction prediction;
    try {
      prediction = predict_pair(backend, pair);
    } catch (const ShapeTooLarge& e) {
      throw e.in(detail::concat(data.path(), ": pair ", i));
    }
    // In the fundamental mode, the network's F is E again and the points are K-normalized.
    const std::vector<double> xs = calibrated_points(pair);
    errors_deg.push_back(pose_error_deg(
        pair, pose_from_network_essential(xs, prediction.logits,
                                          calibrated_essential(pair, prediction.e))));
    if (with_ransac)
      ransac_errors_deg.push_back(
          pose_error_deg(pair, pose_from_ransac_on_inliers(xs, prediction.logits)));
    const Classification c = classify_pair(prediction.logits, pair.ys, geod_th);
    result.precision += c.precision;
    result.recall += c.recall;
    result.f_score += c.f_score;
  }
  const PoseAccuracy accuracy = pose_accuracy(errors_deg);
  result.pairs = pairs;
  result.map5 = accuracy.map5;
  result.map10 = accuracy.map10;
  result.map20 = accuracy.map20;
  if (with_ransac) {
    const PoseAccuracy ransac = pose_accuracy(ransac_errors_deg);
    result.with_ransac = true;
    result.map5_ransac = ransac.map5;
    result.map10_ransac = ransac.map10;
    result.map20_ransac = ransac.map20;
  }
  if (pairs > 0) {
    result.precision /= static_cast<double>(pairs);
    result.recall /= static_cast<double>(pairs);
    result.f_score /= static_cast<double>(pairs);
  }
  return result;
}

}  // namespace oanet
