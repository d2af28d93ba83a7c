// Evaluation in fundamental mode (host/eval/calibrated_pair.h): the points and the network's F
// are taken back to the calibrated frame before the protocol runs, so an oracle F gives the same
// poses as the oracle E of the essential mode.
#include <gtest/gtest.h>

#include <numbers>

#include "host/data/dataset.h"
#include "host/data/pose_labels.h"
#include "host/data/synthetic_pairs.h"
#include "host/eval/calibrated_pair.h"
#include "host/eval/evaluator.h"
#include "host/eval/pose_error.h"
#include "host/eval/pose_estimation.h"
#include "host/geometry/fundamental.h"

namespace oanet {
namespace {

PairRecord synthetic_record(std::int64_t index) {
  SynthOptions o;
  o.points = o.min_points = 600;
  o.outlier_min = o.outlier_max = 0.5;
  o.seed = 11;
  return synthesize_pair(o, index);
}

Matrix3x3 true_essential(const Sample& s) {
  std::array<double, 9> R{};
  for (int i = 0; i < 9; ++i) R[i] = s.R[i];
  return unit_essential(R, {s.t[0], s.t[1], s.t[2]});
}

// Logit +5 on the true inliers, −5 elsewhere.
std::vector<double> oracle_logits(const Sample& s) {
  std::vector<double> logits;
  for (float y : s.ys) logits.push_back(y < 1e-4f ? 5.0 : -5.0);
  return logits;
}

double max_deg(const PoseError& e) {
  return std::max(e.rotation, e.translation) * 180 / std::numbers::pi;
}

TEST(CalibratedPair, PointsOfAFundamentalSampleGoBackToTheDumpsPoints) {
  const PairRecord r = synthetic_record(0);
  DataOptions f;
  f.use_fundamental = true;
  const Sample s = make_sample(r, f, 0, "p");
  const std::vector<double> xs = calibrated_points(s);
  ASSERT_EQ(xs.size(), r.xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) EXPECT_NEAR(xs[i], r.xs[i], 2e-6) << i;
  // Essential mode: the points as they are.
  const Sample e = make_sample(r, {}, 0, "p");
  EXPECT_EQ(calibrated_points(e), std::vector<double>(e.xs.begin(), e.xs.end()));
  const Matrix3x3 E = true_essential(e);
  EXPECT_EQ(calibrated_essential(e, E), E);
}

TEST(CalibratedPair, TheNetworksFBecomesTheEssentialMatrix) {
  DataOptions f;
  f.use_fundamental = true;
  const Sample s = make_sample(synthetic_record(1), f, 1, "p");
  const Matrix3x3 E = true_essential(s);
  const Matrix3x3 back = calibrated_essential(s, network_fundamental_from_essential(E, *s.frames));
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(back[k], E[k], 1e-12);
}

TEST(EvaluatorFundamental, OracleFGivesTheSamePosesAsTheOracleE) {
  DataOptions f;
  f.use_fundamental = true;
  for (std::int64_t index = 0; index < 2; ++index) {
    const PairRecord r = synthetic_record(index);
    const Sample essential = make_sample(r, {}, index, "p");
    const Sample fundamental = make_sample(r, f, index, "p");
    PairPrediction pe{oracle_logits(essential), true_essential(essential)};
    PairPrediction pf{oracle_logits(fundamental),
                      network_fundamental_from_essential(pe.e, *fundamental.frames)};
    const PairResult a = evaluate_pair(essential, &pe, {});
    const PairResult b = evaluate_pair(fundamental, &pf, {});
    EXPECT_LT(max_deg(b.network), 2.0) << "pair " << index;
    EXPECT_NEAR(max_deg(b.network), max_deg(a.network), 0.05) << "pair " << index;
    EXPECT_LT(max_deg(b.network_ransac), 3.0) << "pair " << index;
    EXPECT_LT(max_deg(b.ransac), 5.0) << "pair " << index;
    EXPECT_EQ(b.classification.precision, a.classification.precision);
  }
}

TEST(EvaluatorFundamental, AnFInTheWrongFramesGivesAPoorPose) {
  // Without the conversion the F of the Hartley frames is no essential matrix of the points:
  // the check that the conversion is what makes the pose right.
  DataOptions f;
  f.use_fundamental = true;
  const Sample s = make_sample(synthetic_record(0), f, 0, "p");
  const Matrix3x3 F_n = network_fundamental_from_essential(true_essential(s), *s.frames);
  const std::vector<double> logits = oracle_logits(s);
  const auto error_deg = [&](const std::vector<double>& xs, const Matrix3x3& E) {
    const PoseEstimate p = pose_from_network_essential(xs, logits, E);
    std::array<double, 9> R{};
    for (int i = 0; i < 9; ++i) R[i] = s.R[i];
    return p.ok ? max_deg(pose_error(R, {s.t[0], s.t[1], s.t[2]}, p.R, p.t)) : 180.0;
  };
  EXPECT_LT(error_deg(calibrated_points(s), calibrated_essential(s, F_n)), 2.0);
  EXPECT_GT(error_deg(std::vector<double>(s.xs.begin(), s.xs.end()), F_n), 10.0);
}

}  // namespace
}  // namespace oanet
