#include "host/eval/evaluator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "base/error.h"
#include "host/eval/calibrated_pair.h"
#include "host/eval/pose_estimation.h"

namespace oanet {
namespace {

PoseError error_of(const PoseEstimate& estimate, const Sample& pair) {
  if (!estimate.ok) return failed_pose_error();
  std::array<double, 9> R_gt{};
  std::array<double, 3> t_gt{};
  for (int i = 0; i < 9; ++i) R_gt[i] = pair.R[i];
  for (int i = 0; i < 3; ++i) t_gt[i] = pair.t[i];
  return pose_error(R_gt, t_gt, estimate.R, estimate.t);
}

double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }

MethodSummary summarize(const std::string& name, const std::vector<PairResult>& results,
                        PoseError PairResult::*which) {
  std::vector<double> pose, rot, trans;
  for (const PairResult& r : results) {
    const PoseError& e = r.*which;
    rot.push_back(degrees(e.rotation));
    trans.push_back(degrees(e.translation));
    pose.push_back(std::max(rot.back(), trans.back()));
  }
  MethodSummary s;
  s.name = name;
  s.accuracy = pose_accuracy(pose);
  s.median_rotation_deg = median_value(rot);
  s.median_translation_deg = median_value(trans);
  return s;
}

}  // namespace

PairResult evaluate_pair(const Sample& pair, const PairPrediction* prediction, double geod_th) {
  const std::vector<double> xs = calibrated_points(pair);
  PairResult r;
  r.index = pair.index;
  r.points = pair.points;
  r.ransac = error_of(pose_from_ransac(xs, {}), pair);
  if (!prediction) return r;
  OANET_CHECK(prediction->logits.size() == static_cast<std::size_t>(pair.points), "pair ",
              pair.index, ": the model returned ", prediction->logits.size(), " logits for ",
              pair.points, " correspondences");
  r.has_network = true;
  const std::array<double, 9> E = calibrated_essential(pair, prediction->e);
  r.network = error_of(pose_from_network_essential(xs, prediction->logits, E), pair);
  r.network_ransac = error_of(pose_from_ransac_on_inliers(xs, prediction->logits), pair);
  r.classification = classify_pair(prediction->logits, pair.ys, geod_th);
  return r;
}

Evaluator::Evaluator(std::string data_path, double geod_th)
    : data_path_(std::move(data_path)), geod_th_(geod_th) {}

const PairResult& Evaluator::add(const Sample& pair, const PairPrediction& prediction) {
  results_.push_back(evaluate_pair(pair, &prediction, geod_th_));
  return results_.back();
}

const PairResult& Evaluator::add_baseline(const Sample& pair) {
  results_.push_back(evaluate_pair(pair, nullptr, geod_th_));
  return results_.back();
}

EvalReport Evaluator::report() const {
  EvalReport rep;
  rep.data_path = data_path_;
  rep.pairs = static_cast<std::int64_t>(results_.size());
  rep.per_pair = results_;
  const auto with_network = std::count_if(results_.begin(), results_.end(),
                                          [](const PairResult& r) { return r.has_network; });
  OANET_CHECK(with_network == 0 || with_network == rep.pairs,
              "evaluation mixes pairs with and without network output (", with_network, " of ",
              rep.pairs, ")");
  rep.has_network = rep.pairs > 0 && with_network == rep.pairs;
  if (rep.has_network) {
    rep.methods.push_back(summarize(kMethodNetwork, results_, &PairResult::network));
    rep.methods.push_back(summarize(kMethodNetworkRansac, results_, &PairResult::network_ransac));
    for (const PairResult& r : results_) {
      rep.precision += r.classification.precision / static_cast<double>(rep.pairs);
      rep.recall += r.classification.recall / static_cast<double>(rep.pairs);
      rep.f_score += r.classification.f_score / static_cast<double>(rep.pairs);
      rep.pairs_without_predictions += r.classification.no_predicted;
      rep.pairs_without_inliers += r.classification.no_inliers;
    }
  }
  rep.methods.push_back(summarize(kMethodRansac, results_, &PairResult::ransac));
  return rep;
}

}  // namespace oanet
