// The statistics `oanet stats` prints (host/data/dump_statistics.h), on pairs built by hand whose
// every value is known: a sideways rig (epipolar lines are image rows, so a match moved by δ rows
// is δ/√2 from its line in Sampson terms and δ√2 in the symmetric distance), labelled by the
// dump's episym.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "host/data/dump_statistics.h"
#include "host/data/pose_labels.h"

namespace oanet {
namespace {

constexpr double kF = 1000, kC = 499.5;  // FoV 2 atan(500 / 1000) on both sides

struct Match {
  double u, v, depth;   // image 1 pixel and depth (units of the baseline)
  double rows_off = 0;  // image 2 moved by this many rows (a true match: ≤ a pixel)
  float ratio = 0.5f, mutual = 1;
};

// Camera 2 one unit to the right of camera 1 (X2 = X1 + t, t = (-1, 0, 0)), no rotation, unless
// |R| and |t| say otherwise (then the matches are only labelled, not placed).
PairRecord sideways_pair(const std::vector<Match>& matches,
                         std::array<double, 9> R = {1, 0, 0, 0, 1, 0, 0, 0, 1},
                         std::array<double, 3> t = {-1, 0, 0}) {
  PairRecord r;
  r.points = static_cast<std::int64_t>(matches.size());
  for (const Match& m : matches) {
    const double x = (m.u - kC) / kF, y = (m.v - kC) / kF;
    const double x2 = (x * m.depth + t[0]) / m.depth;  // same depth: no forward motion
    r.xs.insert(r.xs.end(), {static_cast<float>(x), static_cast<float>(y), static_cast<float>(x2),
                             static_cast<float>(y + m.rows_off / kF)});
    r.ratios.push_back(m.ratio);
    r.mutuals.push_back(m.mutual);
  }
  r.ys.resize(matches.size());
  episym_labels(r.xs.data(), r.points, unit_essential(R, t), r.ys.data());
  for (int i = 0; i < 9; ++i)
    r.R[static_cast<std::size_t>(i)] = static_cast<float>(R[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 3; ++i)
    r.t[static_cast<std::size_t>(i)] = static_cast<float>(t[static_cast<std::size_t>(i)]);
  r.cx1 = r.cy1 = r.cx2 = r.cy2 = static_cast<float>(kC);
  r.f1 = r.f2 = {static_cast<float>(kF), static_cast<float>(kF)};
  return r;
}

TEST(DumpStatistics, MeasuresLabelsSideChannelsNoiseAndGeometryOfKnownPairs) {
  std::vector<Match> matches;
  // 10 true matches 0.5 px off their rows at depths 4..13 (so the median depth is 8.5), and
  // 10 wrong ones 40 rows off (far outside the 1e-4 band, ~7 px here), 5 of them passing the
  // ratio test.
  for (int i = 0; i < 10; ++i) matches.push_back({100.0 + 70 * i, 200.0 + 50 * i, 4.0 + i, 0.5});
  for (int i = 0; i < 10; ++i)
    matches.push_back(
        {150.0 + 60 * i, 300.0 + 20 * i, 6, 40, i < 5 ? 0.7f : 0.95f, i < 2 ? 1.0f : 0.0f});
  DumpStatisticsAccumulator accumulator(1e-4, 0.8);
  accumulator.add(sideways_pair(matches));
  const DumpStatistics s = accumulator.result();
  EXPECT_EQ(s.pairs, 1);
  EXPECT_DOUBLE_EQ(s.points.p50, 20);
  EXPECT_DOUBLE_EQ(s.outlier_ratio.p50, 0.5);
  EXPECT_DOUBLE_EQ(s.outlier_ratio_after_ratio_test.p50, 5.0 / 15);  // 10 inliers pass, 5 wrong
  EXPECT_DOUBLE_EQ(s.inliers_passing_ratio_test, 1);
  EXPECT_DOUBLE_EQ(s.outliers_passing_ratio_test, 0.5);
  EXPECT_DOUBLE_EQ(s.mutual_inliers, 1);
  EXPECT_DOUBLE_EQ(s.mutual_outliers, 0.2);
  EXPECT_NEAR(s.ratio_inliers.p50, 0.5, 1e-7);
  EXPECT_NEAR(s.ratio_outliers.p10, 0.7, 1e-7);
  EXPECT_NEAR(s.ratio_outliers.p90, 0.95, 1e-7);
  // Lines are rows: both distances are the 0.5 px row offset; float32 storage of xs.
  EXPECT_NEAR(s.inlier_epipolar_px.p50, 0.5 * std::sqrt(2.0), 1e-3);
  EXPECT_NEAR(s.inlier_sampson_px.p90, 0.5 / std::sqrt(2.0), 1e-3);
  EXPECT_NEAR(s.rotation_deg.p50, 0, 0.05);
  EXPECT_NEAR(s.forward_motion.p50, 0, 1e-6);
  EXPECT_NEAR(s.fov_deg.p50, 2 * std::atan(0.5) * 180 / std::numbers::pi, 1e-3);
  // The row offset barely moves the least-squares depth (the disparity fixes it).
  EXPECT_NEAR(s.depth_over_baseline.p50, 8.5, 0.01);
  EXPECT_NEAR(s.depth_spread.p50, 12.1 / 4.9, 0.01);  // p90 / p10 of 4..13
}

// The pose check's statistic: the inliers that pass the ratio test alone (6 true matches 0.2 px
// off), not the 4 wrong ones 3 px off inside the label band that fail it.
TEST(DumpStatistics, SampsonAfterTheRatioTestLeavesOutTheInliersThatFailIt) {
  std::vector<Match> matches;
  for (int i = 0; i < 6; ++i) matches.push_back({100.0 + 70 * i, 200.0 + 50 * i, 5, 0.2, 0.5f});
  for (int i = 0; i < 4; ++i) matches.push_back({130.0 + 60 * i, 260.0 + 40 * i, 5, 3, 0.9f});
  DumpStatisticsAccumulator accumulator(1e-4, 0.8);
  accumulator.add(sideways_pair(matches));
  const DumpStatistics s = accumulator.result();
  ASSERT_DOUBLE_EQ(s.outlier_ratio.p50, 0);
  EXPECT_NEAR(s.inlier_sampson_px_ratio_test.p90, 0.2 / std::sqrt(2.0), 1e-3);
  EXPECT_GT(s.inlier_sampson_px.p90, 2);
}

TEST(DumpStatistics, RotationAndForwardMotionArePerPair) {
  const double a = 30 * std::numbers::pi / 180;
  const std::array<double, 9> R = {std::cos(a),  0, std::sin(a), 0, 1, 0,
                                   -std::sin(a), 0, std::cos(a)};
  std::vector<Match> matches;
  for (int i = 0; i < 10; ++i) matches.push_back({100.0 + 80 * i, 500, 5});
  DumpStatisticsAccumulator accumulator(1e-4, 0.8);
  accumulator.add(sideways_pair(matches, R, {0, 0, -1}));
  const DumpStatistics s = accumulator.result();
  EXPECT_NEAR(s.rotation_deg.p50, 30, 1e-4);
  EXPECT_NEAR(s.forward_motion.p50, std::cos(a), 1e-6);  // moved along camera 2's axis
}

TEST(DumpStatistics, QuantilesInterpolateAsNumpyAndSkipNonFiniteValues) {
  const Quantiles q = quantiles_of({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, NAN});
  EXPECT_DOUBLE_EQ(q.p10, 1.9);  // numpy.percentile([1..10], 10)
  EXPECT_DOUBLE_EQ(q.p50, 5.5);
  EXPECT_DOUBLE_EQ(q.p90, 9.1);
  EXPECT_TRUE(std::isnan(quantiles_of({}).p50));
}

}  // namespace
}  // namespace oanet
