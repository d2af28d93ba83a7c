// The F against the ground truth (host/eval/fundamental_error.h): the distance on hand-computed
// cases, zero for the true F on exact correspondences in both modes, the ratio-test row's F as
// cv::findFundamentalMat gives it when called here on the same matches, reproducible whatever
// cv::theRNG() holds, and the rows of the report.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "host/data/dataset.h"
#include "host/data/pose_labels.h"
#include "host/data/synthetic_pairs.h"
#include "host/eval/eval_report.h"
#include "host/eval/evaluator.h"
#include "host/eval/fundamental_error.h"
#include "host/geometry/fundamental.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

// 600 matches, half of them outliers; |noise| px on the true matches, clean labels.
PairRecord synthetic_record(std::int64_t index, double noise) {
  SynthOptions o;
  o.points = o.min_points = 600;
  o.outlier_min = o.outlier_max = 0.5;
  o.noise_min = o.noise_max = noise;
  o.near_line_min = o.near_line_max = 0;
  o.seed = 21;
  return synthesize_pair(o, index);
}

DataOptions fundamental_mode() {
  DataOptions o;
  o.use_fundamental = true;
  return o;
}

// The record's matches in pixels, computed here from the dump's fields: x_pix = f·x + c.
std::vector<double> record_pixels(const PairRecord& r) {
  std::vector<double> p;
  for (std::int64_t i = 0; i < r.points; ++i) {
    const float* x = &r.xs[4 * i];
    p.insert(p.end(), {r.f1[0] * double{x[0]} + r.cx1, r.f1[1] * double{x[1]} + r.cy1,
                       r.f2[0] * double{x[2]} + r.cx2, r.f2[1] * double{x[3]} + r.cy2});
  }
  return p;
}

Matrix3x3 to_array(const cv::Mat& F) {
  Matrix3x3 out{};
  for (int k = 0; k < 9; ++k) out[k] = F.at<double>(k / 3, k % 3);
  return out;
}

TEST(SymmetricEpipolarDistance, HandComputedCases) {
  // Horizontal epipolar lines (F = [t]ₓ, t = x̂): x2's line is y = 20, x1's is y = 23, each 3 px
  // away: √(3² + 3²).
  const Matrix3x3 horizontal = {0, 0, 0, 0, 0, -1, 0, 1, 0};
  EXPECT_DOUBLE_EQ(symmetric_epipolar_distances(horizontal, {10, 20, 30, 23})[0], std::sqrt(18.0));
  // A general F: Fx1 = (8, 20, 33), Fᵀx2 = (3.5, 4, 5.5), x2ᵀFx1 = 17; any scale, any sign.
  const Matrix3x3 F = {1, 2, 3, 4, 5, 6, 7, 8, 10};
  const double expected = std::sqrt(17.0 * 17.0 * (1 / 464.0 + 1 / 28.25));
  EXPECT_NEAR(symmetric_epipolar_distances(F, {1, 2, 0.5, -1})[0], expected, 1e-14 * expected);
  Matrix3x3 scaled = F;
  for (double& v : scaled) v *= -3e-4;
  EXPECT_NEAR(symmetric_epipolar_distances(scaled, {1, 2, 0.5, -1})[0], expected, 1e-12 * expected);
  // x1 at the epipole of [t]ₓ, t = (3, 2, 1): it has no epipolar line.
  const Matrix3x3 cross = {0, -1, 2, 1, 0, -3, -2, 3, 0};
  EXPECT_EQ(symmetric_epipolar_distances(cross, {3, 2, 5, 5})[0],
            std::numeric_limits<double>::infinity());
}

TEST(FundamentalError, TheTrueFOnExactCorrespondencesIsZeroInBothModes) {
  const PairRecord r = synthetic_record(0, 0.0);
  for (const DataOptions& mode : {DataOptions{}, fundamental_mode()}) {
    const Sample s = make_sample(r, mode, 0, "p");
    const std::vector<double> pixels = pixel_points(s);
    const std::vector<double> expected = record_pixels(r);
    ASSERT_EQ(pixels.size(), expected.size());
    for (std::size_t i = 0; i < pixels.size(); ++i)
      EXPECT_NEAR(pixels[i], expected[i], 1e-3) << i;  // the Hartley frame's float32 rounding
    const PairFundamental f = evaluate_fundamental(s, nullptr, nullptr, 1e-4, 0, 0.8);
    EXPECT_GT(f.inliers, 250);
    ASSERT_TRUE(f.ground_truth.has_f);
    EXPECT_LT(f.ground_truth.median_px, 1e-3) << "float32 coordinates, no noise";
    // A wrong F is far from zero: the measurement is not blind.
    Sample wrong = s;
    wrong.t = {s.t[1], -s.t[0], s.t[2]};
    const EpipolarError e = epipolar_error(ground_truth_fundamental(wrong), pixels, s, 1e-4);
    EXPECT_GT(e.median_px, 5.0);
  }
}

TEST(FundamentalError, TheRatioTestRowIsFindFundamentalMatOnTheRatioTestMatches) {
  const PairRecord r = synthetic_record(1, 0.5);
  const Sample s = make_sample(r, {}, 1, "p");
  const std::vector<double> pixels = record_pixels(r);
  std::vector<cv::Point2d> p1, p2;
  std::vector<bool> mask;
  for (std::int64_t i = 0; i < r.points; ++i) {
    mask.push_back(r.ratios[i] < 0.8f);
    if (!mask.back()) continue;
    p1.emplace_back(pixels[4 * i], pixels[4 * i + 1]);
    p2.emplace_back(pixels[4 * i + 2], pixels[4 * i + 3]);
  }
  ASSERT_GE(p1.size(), 15u) << "fewer and OpenCV would run LMedS";
  const Matrix3x3 direct = to_array(cv::findFundamentalMat(p1, p2, cv::FM_RANSAC, 1.0, 0.9999));
  const std::optional<Matrix3x3> ours = ransac_fundamental(pixel_points(s), mask);
  ASSERT_TRUE(ours.has_value());
  EXPECT_EQ(*ours, direct);
  const PairFundamental f = evaluate_fundamental(s, nullptr, nullptr, 1e-4, 0, 0.8);
  ASSERT_TRUE(f.ratio_ransac.has_f);
  EXPECT_EQ(f.ratio_ransac.median_px, epipolar_error(direct, pixels, s, 1e-4).median_px);
  EXPECT_LT(f.ratio_ransac.median_px, 3.0);
  // Every match: the baseline row.
  std::vector<cv::Point2d> a1, a2;
  for (std::int64_t i = 0; i < r.points; ++i) {
    a1.emplace_back(pixels[4 * i], pixels[4 * i + 1]);
    a2.emplace_back(pixels[4 * i + 2], pixels[4 * i + 3]);
  }
  const Matrix3x3 all = to_array(cv::findFundamentalMat(a1, a2, cv::FM_RANSAC, 1.0, 0.9999));
  EXPECT_EQ(*ransac_fundamental(pixels, {}), all);
  EXPECT_EQ(f.ransac.median_px, epipolar_error(all, pixels, s, 1e-4).median_px);
}

TEST(FundamentalError, ReproducibleWhateverTheGlobalGeneratorHolds) {
  const Sample s = make_sample(synthetic_record(2, 0.5), {}, 2, "p");
  const std::uint64_t saved = cv::theRNG().state;
  cv::theRNG().state = 1;
  const PairFundamental a = evaluate_fundamental(s, nullptr, nullptr, 1e-4, 0, 0.8);
  const std::optional<Matrix3x3> fa = ransac_fundamental(pixel_points(s), {});
  cv::theRNG().state = 0x9e3779b97f4a7c15ULL;
  const PairFundamental b = evaluate_fundamental(s, nullptr, nullptr, 1e-4, 0, 0.8);
  const std::optional<Matrix3x3> fb = ransac_fundamental(pixel_points(s), {});
  cv::theRNG().state = saved;
  ASSERT_TRUE(fa && fb);
  EXPECT_EQ(*fa, *fb);
  EXPECT_EQ(a.ransac.median_px, b.ransac.median_px);
  EXPECT_EQ(a.ratio_ransac.median_px, b.ratio_ransac.median_px);
}

TEST(FundamentalError, TooFewMatchesOrAZeroFGiveNoF) {
  const Sample s = make_sample(synthetic_record(3, 0.5), {}, 3, "p");
  const std::vector<double> pixels = pixel_points(s);
  std::vector<bool> seven(s.ys.size(), false);
  std::fill(seven.begin(), seven.begin() + 7, true);
  EXPECT_FALSE(ransac_fundamental(pixels, seven).has_value());
  EXPECT_FALSE(epipolar_error(Matrix3x3{}, pixels, s, 1e-4).has_f);
  Matrix3x3 nan{};
  nan[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(epipolar_error(nan, pixels, s, 1e-4).has_f);
  Sample no_k = s;
  no_k.intrinsics.reset();
  test::expect_error_naming([&] { pixel_points(no_k); }, {"pair 3", "intrinsics"});
}

// Logit +5 on the true inliers, −5 elsewhere, and the true E (or its F_n) as the network's.
PairPrediction oracle(const Sample& s) {
  PairPrediction p;
  for (float y : s.ys) p.logits.push_back(y < 1e-4f ? 5.0 : -5.0);
  std::array<double, 9> R{};
  for (int k = 0; k < 9; ++k) R[k] = s.R[k];
  p.e = unit_essential(R, {s.t[0], s.t[1], s.t[2]});
  if (s.frames) p.e = network_fundamental_from_essential(p.e, *s.frames);
  return p;
}

TEST(EvaluatorFundamentalError, ReportsEveryMethodOverThePairsInTheTableAndJson) {
  for (const DataOptions& mode : {DataOptions{}, fundamental_mode()}) {
    Evaluator ev("synthetic.h5");
    for (std::int64_t i = 0; i < 3; ++i) {
      const Sample s = make_sample(synthetic_record(10 + i, 0.5), mode, 10 + i, "p");
      ev.add(s, oracle(s));
    }
    const EvalReport rep = ev.report();
    ASSERT_EQ(rep.fundamental.size(), 5u);
    EXPECT_EQ(rep.fundamental_pairs, 3);
    const std::vector<std::string> names = {kMethodNetwork, kMethodNetworkFRansac,
                                            kMethodRatioFRansac, kMethodFRansac,
                                            kMethodGroundTruthF};
    for (std::size_t m = 0; m < names.size(); ++m) {
      const FundamentalSummary& row = rep.fundamental[m];
      EXPECT_EQ(row.name, names[m]);
      EXPECT_EQ(row.pairs, 3) << row.name;
      EXPECT_EQ(row.pairs_without_f, 0) << row.name;
      // 0.5 px noise: the true F and the oracle's leave its inliers about a pixel off.
      EXPECT_GT(row.median_px, 0.1) << row.name;
      EXPECT_LT(row.median_px, 3.0) << row.name;
      EXPECT_GE(row.mean_px, 0.1) << row.name;
    }
    // The oracle's F is the true F.
    EXPECT_NEAR(rep.fundamental[0].median_px, rep.fundamental[4].median_px, 1e-3);
    std::vector<double> medians;
    for (const PairResult& r : rep.per_pair) medians.push_back(r.fundamental->ransac.median_px);
    EXPECT_EQ(rep.fundamental[3].median_px, median_value(medians));
    const std::string table = format_eval_table(rep);
    EXPECT_NE(table.find("F against the ground truth (3 pairs)"), std::string::npos) << table;
    EXPECT_NE(table.find("\nratio + F-RANSAC   "), std::string::npos) << table;
    const nlohmann::json json = nlohmann::json::parse(eval_report_json(rep));
    const nlohmann::json& f = json.at("fundamental");
    EXPECT_EQ(f.at("pairs"), 3);
    EXPECT_EQ(f.at("ransac_threshold_px"), 1.0);
    EXPECT_EQ(f.at("ransac_confidence"), 0.9999);
    ASSERT_EQ(f.at("methods").size(), 5u);
    EXPECT_EQ(f.at("methods")[2].at("name"), kMethodRatioFRansac);
    EXPECT_NEAR(f.at("methods")[3].at("median_px").get<double>(), rep.fundamental[3].median_px,
                1e-9 * rep.fundamental[3].median_px);  // printed to 10 digits
    EXPECT_TRUE(json.at("per_pair")[0].at("fundamental").at("network_px").is_number());
  }
}

TEST(EvaluatorFundamentalError, BaselineOnlyHasTheRansacRowsAndNoIntrinsicsNoTable) {
  Evaluator ev("b.h5");
  Sample s = make_sample(synthetic_record(20, 0.5), {}, 20, "p");
  ev.add_baseline(s);
  const EvalReport rep = ev.report();
  ASSERT_EQ(rep.fundamental.size(), 3u);
  EXPECT_EQ(rep.fundamental[0].name, kMethodRatioFRansac);
  EXPECT_EQ(rep.fundamental[1].name, kMethodFRansac);
  EXPECT_FALSE(nlohmann::json::parse(eval_report_json(rep))
                   .at("per_pair")[0]
                   .at("fundamental")
                   .contains("network_px"));
  Evaluator without("k.h5");
  s.intrinsics.reset();
  without.add_baseline(s);
  const EvalReport none = without.report();
  EXPECT_TRUE(none.fundamental.empty());
  EXPECT_EQ(format_eval_table(none).find("F against"), std::string::npos);
  EXPECT_FALSE(nlohmann::json::parse(eval_report_json(none)).contains("fundamental"));
}

}  // namespace
}  // namespace oanet
