// The published evaluation protocol on hand-made cases with known answers.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "host/data/dataset.h"
#include "host/data/pose_labels.h"
#include "host/data/synthetic_pairs.h"
#include "host/eval/eval_report.h"
#include "host/eval/evaluator.h"
#include "host/eval/metrics.h"
#include "host/eval/pose_error.h"
#include "host/eval/pose_estimation.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

std::array<double, 9> rotation(const Eigen::Vector3d& axis, double angle) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  std::array<double, 9> a{};
  for (int i = 0; i < 9; ++i) a[i] = R(i / 3, i % 3);
  return a;
}

std::array<double, 9> multiply(const std::array<double, 9>& A, const std::array<double, 9>& B) {
  std::array<double, 9> C{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) C[r * 3 + c] += A[r * 3 + k] * B[k * 3 + c];
  return C;
}

const std::array<double, 9> kIdentity = {1, 0, 0, 0, 1, 0, 0, 0, 1};

TEST(PoseError, IdenticalPosesGiveTheClampedMinimumNotZero) {
  const PoseError e = pose_error(kIdentity, {0, 0, 1}, kIdentity, {0, 0, 2});
  // The 1e-15 clamps bound the errors below by acos(1 − 2e-15) ≈ 6.3e-8 and
  // acos(√(1 − 1e-15)) ≈ 3.3e-8 rad; the +1e-15 in the normalizations and double rounding add a
  // few times that, as in the published numpy code. Far below anything that moves a histogram bin.
  EXPECT_GE(e.rotation, 0.99 * std::acos(1 - 2e-15));
  EXPECT_GE(e.translation, 0.99 * std::acos(std::sqrt(1 - 1e-15)));
  EXPECT_LT(e.rotation, 1e-6);
  EXPECT_LT(e.translation, 1e-6);
}

TEST(PoseError, KnownRotationAnglesAreGeodesic) {
  const std::array<double, 9> R_gt = rotation({0.3, -1, 0.5}, 0.7);
  for (double deg : {1.0, 10.0, 45.0, 90.0, 179.0}) {
    const std::array<double, 9> R = multiply(R_gt, rotation({1, 2, 3}, deg * kDeg));
    const PoseError e = pose_error(R_gt, {1, 0, 0}, R, {1, 0, 0});
    EXPECT_NEAR(e.rotation / kDeg, deg, 1e-6 * deg) << deg;  // rel. 1e-6: double eigen solve
  }
  // Quaternion sign ambiguity: q and −q are the same rotation.
  const std::array<double, 4> q = quaternion_from_matrix(rotation({0, 0, 1}, 200 * kDeg));
  EXPECT_GE(q[0], 0.0);
  EXPECT_NEAR(std::abs(q[3]), std::sin(100 * kDeg), 1e-12);
}

TEST(PoseError, TranslationAngleIsSignInvariant) {
  EXPECT_LT(pose_error(kIdentity, {1, 2, 3}, kIdentity, {-1, -2, -3}).translation, 1e-7);
  EXPECT_NEAR(pose_error(kIdentity, {1, 0, 0}, kIdentity, {0, 5, 0}).translation / kDeg, 90.0,
              1e-6);
  const double c = std::cos(60 * kDeg), s = std::sin(60 * kDeg);
  EXPECT_NEAR(pose_error(kIdentity, {1, 0, 0}, kIdentity, {c, s, 0}).translation / kDeg, 60.0,
              1e-9 * 60);
  EXPECT_NEAR(pose_error(kIdentity, {1, 0, 0}, kIdentity, {-c, s, 0}).translation / kDeg, 60.0,
              1e-9 * 60);  // 120° folds to 60°
  EXPECT_DOUBLE_EQ(failed_pose_error().rotation, std::numbers::pi);
  EXPECT_DOUBLE_EQ(failed_pose_error().translation, std::numbers::pi / 2);
}

TEST(PoseAccuracy, HistogramEdgesFollowNumpy) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // [0,5): 0, 4.999 | [5,10): 5 | [10,15): 10 | [25,30]: 29.9, 30 | outside: 30.0001, NaN
  const PoseAccuracy a = pose_accuracy({0, 4.999, 5, 10, 29.9, 30, 30.0001, nan});
  const std::array<double, 6> expected = {2 / 8., 3 / 8., 4 / 8., 4 / 8., 4 / 8., 6 / 8.};
  for (int b = 0; b < 6; ++b) EXPECT_DOUBLE_EQ(a.cumulative[b], expected[b]) << b;
  EXPECT_DOUBLE_EQ(a.map5, 0.25);
  EXPECT_DOUBLE_EQ(a.map10, (0.25 + 0.375) / 2);
  EXPECT_DOUBLE_EQ(a.map20, (0.25 + 0.375 + 0.5 + 0.5) / 4);
  EXPECT_EQ(a.pairs, 8);
  const PoseAccuracy empty = pose_accuracy({});
  EXPECT_EQ(empty.map5, 0.0);
  EXPECT_EQ(empty.pairs, 0);
  EXPECT_DOUBLE_EQ(median_value({3, 1, 2, 10}), 2.5);
}

TEST(Classification, PrecisionRecallAndTheZeroDenominatorCases) {
  // gt inliers: 0, 1, 2 (ys < 1e-4); predicted (logit > 0): 1, 2, 3, 4.
  const std::vector<float> ys = {0, 1e-5f, 9e-5f, 1e-4f, 1, 1};
  const Classification c = classify_pair({-1, 1, 2, 0.5, 3, 0}, ys, 1e-4);
  EXPECT_DOUBLE_EQ(c.precision, 2.0 / 4);
  EXPECT_DOUBLE_EQ(c.recall, 2.0 / 3);
  EXPECT_NEAR(c.f_score, 2 * 0.5 * (2.0 / 3) / (0.5 + 2.0 / 3), 1e-14);
  // logit exactly 0 is not a prediction; no predictions gives P = 0 (published: NaN).
  const Classification none = classify_pair({0, 0, -1, -1, -1, -1}, ys, 1e-4);
  EXPECT_TRUE(none.no_predicted);
  EXPECT_EQ(none.precision, 0.0);
  EXPECT_EQ(none.recall, 0.0);
  EXPECT_EQ(none.f_score, 0.0);
  const Classification no_gt = classify_pair({1, 1}, {1, 1}, 1e-4);
  EXPECT_TRUE(no_gt.no_inliers);
  EXPECT_EQ(no_gt.precision, 0.0);
  EXPECT_EQ(no_gt.recall, 0.0);
}

// A synthetic pair with an oracle "network": logit +5 on true inliers, −5 elsewhere, and the
// true E as the network's E.
struct OraclePair {
  Sample sample;
  PairPrediction prediction;
};

OraclePair oracle_pair(double outliers, std::int64_t index) {
  SynthOptions o;
  o.points = o.min_points = 600;
  o.outlier_min = o.outlier_max = outliers;
  o.seed = 11;
  OraclePair p;
  p.sample = make_sample(synthesize_pair(o, index), {}, index, "oracle");
  for (float y : p.sample.ys) p.prediction.logits.push_back(y < 1e-4f ? 5.0 : -5.0);
  std::array<double, 9> R{};
  for (int i = 0; i < 9; ++i) R[i] = p.sample.R[i];
  p.prediction.e = unit_essential(R, {p.sample.t[0], p.sample.t[1], p.sample.t[2]});
  return p;
}

double max_error_deg(const PoseError& e) { return std::max(e.rotation, e.translation) / kDeg; }

TEST(Evaluator, TrueEssentialAsNetworkOutputRecoversThePose) {
  const OraclePair p = oracle_pair(0.5, 0);
  const PairResult r = evaluate_pair(p.sample, &p.prediction, {});
  // Pixel noise of ≤ 1.5 px with f ≥ 500 px: the decomposed pose is within a degree or two.
  EXPECT_LT(max_error_deg(r.network), 2.0);
  EXPECT_LT(max_error_deg(r.network_ransac), 3.0);
  EXPECT_LT(max_error_deg(r.ransac), 5.0);
  EXPECT_DOUBLE_EQ(r.classification.precision, 1.0);
  EXPECT_DOUBLE_EQ(r.classification.recall, 1.0);
}

TEST(PoseEstimation, TopTenPercentSelectionCountsTiesAndNeedsFivePoints) {
  const OraclePair p = oracle_pair(0.3, 1);
  std::vector<double> xs(p.sample.xs.begin(), p.sample.xs.begin() + 30 * 4);
  std::vector<double> logits(30);
  for (int i = 0; i < 30; ++i) logits[i] = i;  // distinct: num_top 3 → the top 4 → fewer than 5
  const PoseEstimate few = pose_from_network_essential(xs, logits, p.prediction.e);
  EXPECT_FALSE(few.ok);
  EXPECT_EQ(few.used, 4);
  std::fill(logits.begin(), logits.end(), 1.0);  // all tied: every point passes the threshold
  EXPECT_EQ(pose_from_network_essential(xs, logits, p.prediction.e).used, 30);
}

TEST(PoseEstimation, RansacMaskIsLogitAtLeastZeroOrAllWhenAllPositive) {
  const OraclePair p = oracle_pair(0.3, 2);
  const std::vector<double> xs(p.sample.xs.begin(), p.sample.xs.end());
  std::vector<double> logits(p.sample.points, 2.0);
  logits[0] = 0.5;  // all positive: min is the threshold, so all points enter
  EXPECT_EQ(pose_from_ransac_on_inliers(xs, logits).used, p.sample.points);
  logits[0] = -1;
  logits[1] = 0;  // 0 is included (≥ 0)
  EXPECT_EQ(pose_from_ransac_on_inliers(xs, logits).used, p.sample.points - 1);
  std::fill(logits.begin(), logits.end(), -1.0);
  logits[0] = logits[1] = logits[2] = logits[3] = 1;  // 4 points: fewer than 5, failure
  EXPECT_FALSE(pose_from_ransac_on_inliers(xs, logits).ok);
}

TEST(Evaluator, ReportSummarizesEveryMethodAndWritesJson) {
  Evaluator ev("synthetic.h5");
  for (int i = 0; i < 3; ++i) {
    const OraclePair p = oracle_pair(0.4, 10 + i);
    ev.add(p.sample, p.prediction);
  }
  EvalReport rep = ev.report();
  rep.checkpoint = "model \"a\".h5";  // the caller names the model it evaluated
  ASSERT_EQ(rep.methods.size(), 4u);
  EXPECT_EQ(rep.methods[0].name, kMethodNetwork);
  EXPECT_EQ(rep.methods[1].name, kMethodNetworkRansac);
  EXPECT_EQ(rep.methods[2].name, kMethodNetworkRatioRansac);  // a dump's pairs have ratios
  EXPECT_EQ(rep.methods[3].name, kMethodRansac);
  EXPECT_DOUBLE_EQ(rep.methods[0].accuracy.map5, 1.0);  // the oracle is within 5° on every pair
  EXPECT_DOUBLE_EQ(rep.precision, 1.0);
  const std::string table = format_eval_table(rep);
  EXPECT_NE(table.find("mAP@5"), std::string::npos);
  EXPECT_NE(table.find("100.00"), std::string::npos);
  EXPECT_NE(table.find("Model: model \"a\".h5\n"), std::string::npos) << table;
  // The name column is counted in characters, not bytes ("∩" is three): the rows line up.
  EXPECT_NE(table.find("\nOANet ∩ ratio + RANSAC   100.00"), std::string::npos) << table;
  EXPECT_NE(table.find("\nRANSAC                 "), std::string::npos) << table;
  const nlohmann::json json = nlohmann::json::parse(eval_report_json(rep), nullptr, false);
  ASSERT_TRUE(json.is_object()) << eval_report_json(rep);
  EXPECT_EQ(json.at("checkpoint"), rep.checkpoint);
  ASSERT_EQ(json.at("methods").size(), 4u);
  for (const nlohmann::json& method : json.at("methods"))
    EXPECT_TRUE(method.at("map20").is_number()) << method.dump();
  EXPECT_EQ(json.at("per_pair").size(), 3u);

  Evaluator baseline("b.h5");
  baseline.add_baseline(oracle_pair(0.4, 10).sample);
  const EvalReport b = baseline.report();
  ASSERT_EQ(b.methods.size(), 1u);
  EXPECT_FALSE(b.has_network);
  EXPECT_FALSE(nlohmann::json::parse(eval_report_json(b)).contains("checkpoint"));
  baseline.add(oracle_pair(0.4, 11).sample, oracle_pair(0.4, 11).prediction);
  test::expect_error_naming([&] { baseline.report(); }, {"mixes"});
}

}  // namespace
}  // namespace oanet
