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

// RANSAC on the network's matches with logit ≥ |threshold|, and on those that also pass the
// ratio test, with the classification of logit > |threshold|: one point of the curve.
PairThresholdResult at_threshold(const Sample& pair, const std::vector<double>& xs,
                                 const std::vector<double>& logits, double threshold,
                                 const EvalProtocol& protocol) {
  PairThresholdResult r;
  std::vector<bool> selection = ransac_selection(logits, threshold);
  r.ransac_matches = std::count(selection.begin(), selection.end(), true);
  r.ransac = error_of(pose_from_ransac(xs, selection), pair);
  apply_ratio_test(selection, pair.ratios, protocol.ratio_threshold);
  r.ratio_ransac_matches = std::count(selection.begin(), selection.end(), true);
  r.ratio_ransac = error_of(pose_from_ransac(xs, selection), pair);
  r.classification = classify_pair(logits, pair.ys, protocol.geod_th, threshold);
  return r;
}

FundamentalSummary summarize_fundamental(const std::string& name,
                                         const std::vector<PairResult>& results,
                                         EpipolarError PairFundamental::*which) {
  FundamentalSummary s;
  s.name = name;
  std::vector<double> medians;
  for (const PairResult& r : results) {
    if (!r.fundamental) continue;
    const EpipolarError& e = (*r.fundamental).*which;
    if (!e.has_f)
      ++s.pairs_without_f;
    else if (r.fundamental->inliers > 0)
      medians.push_back(e.median_px);
  }
  s.pairs = static_cast<std::int64_t>(medians.size());
  for (double m : medians) s.mean_px += m / static_cast<double>(s.pairs);
  s.median_px = median_value(medians);
  return s;
}

void summarize_fundamental(EvalReport& rep, const std::vector<PairResult>& results) {
  for (const PairResult& r : results) {
    if (!r.fundamental) continue;
    ++rep.fundamental_pairs;
    rep.fundamental_pairs_without_inliers += r.fundamental->inliers == 0;
  }
  if (rep.fundamental_pairs == 0) return;
  auto& rows = rep.fundamental;
  if (rep.has_network) {
    rows.push_back(summarize_fundamental(kMethodNetwork, results, &PairFundamental::network));
    rows.push_back(
        summarize_fundamental(kMethodNetworkFRansac, results, &PairFundamental::network_ransac));
  }
  rows.push_back(
      summarize_fundamental(kMethodRatioFRansac, results, &PairFundamental::ratio_ransac));
  rows.push_back(summarize_fundamental(kMethodFRansac, results, &PairFundamental::ransac));
  rows.push_back(
      summarize_fundamental(kMethodGroundTruthF, results, &PairFundamental::ground_truth));
}

}  // namespace

PairResult evaluate_pair(const Sample& pair, const PairPrediction* prediction,
                         const EvalProtocol& protocol) {
  OANET_CHECK(!prediction || prediction->logits.size() == static_cast<std::size_t>(pair.points),
              "pair ", pair.index, ": the model returned ", prediction->logits.size(),
              " logits for ", pair.points, " correspondences");
  const std::vector<double> xs = calibrated_points(pair);
  PairResult r;
  r.index = pair.index;
  r.points = pair.points;
  r.ransac = error_of(pose_from_ransac(xs, {}), pair);
  if (pair.intrinsics && !pair.ratios.empty())
    r.fundamental = evaluate_fundamental(pair, prediction ? &prediction->logits : nullptr,
                                         prediction ? &prediction->e : nullptr, protocol.geod_th,
                                         protocol.logit_threshold, protocol.ratio_threshold);
  if (!prediction) return r;
  const std::vector<double>& logits = prediction->logits;
  r.has_network = true;
  const std::array<double, 9> E = calibrated_essential(pair, prediction->e);
  r.network = error_of(pose_from_network_essential(xs, logits, E), pair);
  r.network_ransac =
      error_of(pose_from_ransac_on_inliers(xs, logits, protocol.logit_threshold), pair);
  r.classification = classify_pair(logits, pair.ys, protocol.geod_th);
  r.has_ratio_test = !pair.ratios.empty();
  OANET_CHECK(r.has_ratio_test || !protocol.threshold_curve, "pair ", pair.index,
              ": the threshold curve needs each match's ratio, and this pair has none");
  if (r.has_ratio_test) {
    std::vector<bool> selection = ransac_selection(logits, protocol.logit_threshold);
    apply_ratio_test(selection, pair.ratios, protocol.ratio_threshold);
    r.network_ratio_ransac = error_of(pose_from_ransac(xs, selection), pair);
  }
  if (protocol.threshold_curve)
    for (double t : curve_thresholds(protocol.logit_threshold))
      r.curve.push_back(at_threshold(pair, xs, logits, t, protocol));
  return r;
}

Evaluator::Evaluator(std::string data_path, EvalProtocol protocol)
    : data_path_(std::move(data_path)), protocol_(protocol) {}

const PairResult& Evaluator::add(const Sample& pair, const PairPrediction& prediction) {
  results_.push_back(evaluate_pair(pair, &prediction, protocol_));
  return results_.back();
}

const PairResult& Evaluator::add_baseline(const Sample& pair) {
  results_.push_back(evaluate_pair(pair, nullptr, protocol_));
  return results_.back();
}

EvalReport Evaluator::report() const {
  EvalReport rep;
  rep.data_path = data_path_;
  rep.protocol = protocol_;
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
    const auto with_ratios = std::count_if(results_.begin(), results_.end(),
                                           [](const PairResult& r) { return r.has_ratio_test; });
    OANET_CHECK(with_ratios == 0 || with_ratios == rep.pairs,
                "evaluation mixes pairs with and without ratios (", with_ratios, " of ", rep.pairs,
                ")");
    rep.has_ratio_test = with_ratios == rep.pairs;
    if (rep.has_ratio_test)
      rep.methods.push_back(
          summarize(kMethodNetworkRatioRansac, results_, &PairResult::network_ratio_ransac));
    for (const PairResult& r : results_) {
      rep.precision += r.classification.precision / static_cast<double>(rep.pairs);
      rep.recall += r.classification.recall / static_cast<double>(rep.pairs);
      rep.f_score += r.classification.f_score / static_cast<double>(rep.pairs);
      rep.pairs_without_predictions += r.classification.no_predicted;
      rep.pairs_without_inliers += r.classification.no_inliers;
    }
  }
  rep.methods.push_back(summarize(kMethodRansac, results_, &PairResult::ransac));
  if (rep.has_network && protocol_.threshold_curve) {
    const std::vector<double> thresholds = curve_thresholds(protocol_.logit_threshold);
    for (std::size_t k = 0; k < thresholds.size(); ++k) {
      std::vector<PairThresholdResult> at;
      for (const PairResult& r : results_) at.push_back(r.curve.at(k));
      rep.curve.push_back(summarize_threshold(thresholds[k], at));
    }
  }
  summarize_fundamental(rep, results_);
  return rep;
}

}  // namespace oanet
