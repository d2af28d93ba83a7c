// The ratio-test row and the logit-threshold curve of the evaluator on synthetic pairs with a
// graded "network": every figure recomputed here from the pair, the logits and the ratios.
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <sstream>

#include "host/data/dataset.h"
#include "host/data/synthetic_pairs.h"
#include "host/eval/evaluator.h"
#include "host/eval/match_selection.h"
#include "host/eval/pose_estimation.h"
#include "host/eval/threshold_curve.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

// A pair whose logits spread over [-5, 5]: ±2 by the label plus a ramp, so that every
// threshold of the grid selects another set.
struct GradedPair {
  Sample sample;
  PairPrediction prediction;
  std::vector<double> xs;  // what the estimators take (essential mode: the normalized xs)
};

GradedPair graded_pair(std::int64_t index) {
  SynthOptions o;
  o.points = o.min_points = 300;
  o.outlier_min = o.outlier_max = 0.5;
  o.seed = 5;
  GradedPair p;
  p.sample = make_sample(synthesize_pair(o, index), {}, index, "graded");
  for (std::int64_t i = 0; i < p.sample.points; ++i)
    p.prediction.logits.push_back((p.sample.ys[i] < 1e-4f ? 2.0 : -2.0) + (i % 13 - 6) * 0.5);
  p.prediction.e = {0, 0, 0, 0, 0, -1, 0, 1, 0};  // any E: the RANSAC rows do not use it
  p.xs.assign(p.sample.xs.begin(), p.sample.xs.end());
  return p;
}

PoseError error_against_truth(const Sample& pair, const PoseEstimate& estimate) {
  if (!estimate.ok) return failed_pose_error();
  std::array<double, 9> R{};
  std::array<double, 3> t{};
  std::copy(pair.R.begin(), pair.R.end(), R.begin());
  std::copy(pair.t.begin(), pair.t.end(), t.begin());
  return pose_error(R, t, estimate.R, estimate.t);
}

void expect_same(const PoseError& a, const PoseError& b, const std::string& what) {
  EXPECT_EQ(a.rotation, b.rotation) << what;
  EXPECT_EQ(a.translation, b.translation) << what;
}

// The matches with logit ≥ t and, with |ratio_test|, ratio < 0.8 (float32), written out here.
std::vector<bool> selected(const GradedPair& p, double t, bool ratio_test) {
  std::vector<bool> mask(p.prediction.logits.size());
  for (std::size_t i = 0; i < mask.size(); ++i)
    mask[i] = p.prediction.logits[i] >= t && (!ratio_test || p.sample.ratios[i] < 0.8f);
  return mask;
}

// max(err_R, err_t) in degrees of RANSAC on |mask|.
double error_deg(const GradedPair& p, const std::vector<bool>& mask) {
  const PoseError e = error_against_truth(p.sample, pose_from_ransac(p.xs, mask));
  return std::max(e.rotation, e.translation) * 180 / std::numbers::pi;
}

TEST(RatioTestRow, IsRansacOnTheMatchesWithLogitAtLeastTAndRatioBelowTheRatioTest) {
  for (const double T : {0.0, 1.5}) {
    EvalProtocol protocol;
    protocol.logit_threshold = T;
    for (std::int64_t index = 0; index < 2; ++index) {
      const GradedPair p = graded_pair(index);
      ASSERT_EQ(p.sample.ratios.size(), static_cast<std::size_t>(p.sample.points));
      const std::vector<bool> logit_only = selected(p, T, false), both = selected(p, T, true);
      ASSERT_NE(logit_only, both) << "the fixture's ratio test must remove selected matches";
      const PairResult r = evaluate_pair(p.sample, &p.prediction, protocol);
      ASSERT_TRUE(r.has_ratio_test);
      const std::string where = "T " + std::to_string(T) + ", pair " + std::to_string(index);
      expect_same(r.network_ratio_ransac,
                  error_against_truth(p.sample, pose_from_ransac(p.xs, both)), where);
      expect_same(r.network_ransac,
                  error_against_truth(p.sample, pose_from_ransac(p.xs, logit_only)), where);
    }
  }
}

TEST(RatioTestRow, IsAMethodOfTheReportWhenEveryPairHasRatiosAndAMixIsAnError) {
  Evaluator ev("graded.h5");
  for (std::int64_t index = 0; index < 2; ++index) {
    const GradedPair p = graded_pair(index);
    ev.add(p.sample, p.prediction);
  }
  const EvalReport rep = ev.report();
  EXPECT_TRUE(rep.has_ratio_test);
  ASSERT_EQ(rep.methods.size(), 4u);
  EXPECT_EQ(rep.methods[2].name, kMethodNetworkRatioRansac);
  EXPECT_EQ(rep.methods[2].accuracy.pairs, 2);
  EXPECT_EQ(rep.protocol.ratio_threshold, kRatioTestThreshold);

  GradedPair without = graded_pair(2);  // e.g. a pair of `oanet match --pairs` without ratios
  without.sample.ratios.clear();
  ev.add(without.sample, without.prediction);
  test::expect_error_naming([&] { ev.report(); }, {"mixes pairs with and without ratios"});
  EvalProtocol curve;
  curve.threshold_curve = true;
  test::expect_error_naming([&] { evaluate_pair(without.sample, &without.prediction, curve); },
                            {"pair 2", "threshold curve needs each match's ratio"});
}

TEST(MatchSelection, RansacTakesTiesTheClassificationDoesNot) {
  EXPECT_EQ(ransac_selection({-1, 0.5, 1, 2}, 1), (std::vector<bool>{false, false, true, true}));
  std::vector<bool> s = {true, true, false, true};
  apply_ratio_test(s, {0.5f, 0.8f, 0.1f, 0.79f}, 0.8);  // 0.8 fails: the test is ratio < 0.8
  EXPECT_EQ(s, (std::vector<bool>{true, false, false, true}));
  test::expect_error_naming([&] { apply_ratio_test(s, {0.5f}, 0.8); }, {"1 ratios for 4"});
  // logit > t for the classification: at t = 1 the predicted inliers are 2 and 3 of 4.
  const Classification c = classify_pair({-1, 1, 2, 3}, {1, 1, 0, 1}, 1e-4, 1);
  EXPECT_DOUBLE_EQ(c.precision, 0.5);
  EXPECT_DOUBLE_EQ(c.recall, 1.0);
}

TEST(ThresholdCurve, GridIsMinusFourToFourByHalvesAndTheGivenThreshold) {
  const std::vector<double> grid = curve_thresholds(0);
  ASSERT_EQ(grid.size(), 17u);
  EXPECT_EQ(grid.front(), -4);
  EXPECT_EQ(grid[8], 0);
  EXPECT_EQ(grid.back(), 4);
  EXPECT_EQ(curve_thresholds(1.5), grid);  // on the grid already
  const std::vector<double> with = curve_thresholds(0.7);
  ASSERT_EQ(with.size(), 18u);
  EXPECT_TRUE(std::is_sorted(with.begin(), with.end()));
  EXPECT_NE(std::find(with.begin(), with.end(), 0.7), with.end());
}

TEST(ThresholdCurve, EveryPointIsWhatTheThresholdSelectsAndRecallFallsWithIt) {
  EvalProtocol protocol;
  protocol.logit_threshold = 0.7;  // off the grid: the curve gets it too
  protocol.threshold_curve = true;
  Evaluator ev("graded.h5", protocol);
  std::vector<GradedPair> pairs;
  for (std::int64_t index = 0; index < 3; ++index) {
    pairs.push_back(graded_pair(index));
    ev.add(pairs.back().sample, pairs.back().prediction);
  }
  const EvalReport rep = ev.report();
  const std::vector<double> thresholds = curve_thresholds(0.7);
  ASSERT_EQ(rep.curve.size(), thresholds.size());
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    const double t = thresholds[k];
    const ThresholdPoint& point = rep.curve[k];
    EXPECT_EQ(point.threshold, t);
    double precision = 0, recall = 0, matches = 0, ratio_matches = 0;
    std::vector<double> ransac_deg, ratio_deg;
    for (const GradedPair& p : pairs) {
      double tp = 0, predicted = 0, actual = 0;
      for (std::int64_t i = 0; i < p.sample.points; ++i) {
        const bool pred = p.prediction.logits[i] > t, truth = p.sample.ys[i] < 1e-4f;
        tp += pred && truth;
        predicted += pred;
        actual += truth;
      }
      precision += (predicted > 0 ? tp / predicted : 0) / 3;
      recall += tp / actual / 3;
      const std::vector<bool> logit_only = selected(p, t, false), both = selected(p, t, true);
      matches += static_cast<double>(std::count(logit_only.begin(), logit_only.end(), true)) / 3;
      ratio_matches += static_cast<double>(std::count(both.begin(), both.end(), true)) / 3;
      ransac_deg.push_back(error_deg(p, logit_only));
      ratio_deg.push_back(error_deg(p, both));
    }
    const std::string at = "t = " + std::to_string(t);
    EXPECT_NEAR(point.precision, precision, 1e-12) << at;
    EXPECT_NEAR(point.recall, recall, 1e-12) << at;
    EXPECT_NEAR(point.ransac_matches, matches, 1e-9) << at;
    EXPECT_NEAR(point.ratio_ransac_matches, ratio_matches, 1e-9) << at;
    EXPECT_EQ(point.ransac.map20, pose_accuracy(ransac_deg).map20) << at;
    EXPECT_EQ(point.ratio_ransac.map5, pose_accuracy(ratio_deg).map5) << at;
    if (k > 0) {
      EXPECT_LE(point.recall, rep.curve[k - 1].recall) << at;
      EXPECT_LE(point.ransac_matches, rep.curve[k - 1].ransac_matches) << at;
    }
  }
  EXPECT_LT(rep.curve.back().recall, rep.curve.front().recall);  // the grid spans the logits
  // The curve's point at the evaluation's T is its RANSAC rows.
  const auto at_T = std::find(thresholds.begin(), thresholds.end(), 0.7) - thresholds.begin();
  EXPECT_EQ(rep.curve[at_T].ransac.map20, rep.methods[1].accuracy.map20);
  EXPECT_EQ(rep.curve[at_T].ratio_ransac.map20, rep.methods[2].accuracy.map20);
}

TEST(ThresholdCurve, CsvHasAHeaderAndOneRowAThresholdAtFullPrecision) {
  ThresholdPoint a, b;
  a.threshold = -0.5;
  a.precision = 1.0 / 3;
  b.threshold = 0.7;
  b.ratio_ransac.map20 = 0.25;
  std::istringstream csv(threshold_curve_csv({a, b}));
  std::string header, first, second, rest;
  std::getline(csv, header);
  std::getline(csv, first);
  std::getline(csv, second);
  EXPECT_FALSE(std::getline(csv, rest));
  EXPECT_EQ(header.rfind("threshold,precision,recall,f_score,", 0), 0u) << header;
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 12);
  EXPECT_EQ(first.rfind("-0.5,0.33333333333333331,0,", 0), 0u) << first;  // round-trips
  EXPECT_EQ(second.substr(second.rfind(',') + 1), "0.25") << second;
}

}  // namespace
}  // namespace oanet
