// `oanet synth` data: reproducible, the outlier fractions and keypoint noise its options ask for,
// labels from the true pose, and ratio/mutual values with the laws measured on real dumps.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <utility>
#include <vector>

#include "host/core/config.h"
#include "host/data/dataset.h"
#include "host/data/dump_file.h"
#include "host/data/dump_statistics.h"
#include "host/data/pose_labels.h"
#include "host/data/synthetic_pairs.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

SynthOptions options(double outliers, std::int64_t points = 1000) {
  SynthOptions o;
  o.pairs = 4;
  o.points = o.min_points = points;
  o.outlier_min = o.outlier_max = outliers;
  o.seed = 3;
  return o;
}

TEST(Synth, IsReproducibleAndEachPairIndependentOfThePairCount) {
  const PairRecord a = synthesize_pair(options(0.5), 2);
  SynthOptions more = options(0.5);
  more.pairs = 100;
  const PairRecord b = synthesize_pair(more, 2);
  EXPECT_EQ(a.xs, b.xs);
  EXPECT_EQ(a.ys, b.ys);
  EXPECT_EQ(a.ratios, b.ratios);
  EXPECT_NE(synthesize_pair(options(0.5), 3).xs, a.xs);
  SynthOptions other_seed = options(0.5);
  other_seed.seed = 4;
  EXPECT_NE(synthesize_pair(other_seed, 2).xs, a.xs);
}

// The Sampson distance, in pixels, of correspondence |k| from the epipolar line of the pair's
// true pose (|p2ᵀFp1| over the norm of its gradient in the four pixel coordinates).
double sampson_px(const PairRecord& r, std::int64_t k) {
  Eigen::Matrix3d R, K1, K2, tx;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = r.R[static_cast<std::size_t>(i)];
  tx << 0, -r.t[2], r.t[1], r.t[2], 0, -r.t[0], -r.t[1], r.t[0], 0;
  K1 << r.f1[0], 0, r.cx1, 0, r.f1[1], r.cy1, 0, 0, 1;
  K2 << r.f2[0], 0, r.cx2, 0, r.f2[1], r.cy2, 0, 0, 1;
  const Eigen::Matrix3d F = K2.inverse().transpose() * tx * R * K1.inverse();
  const float* x = &r.xs[static_cast<std::size_t>(4 * k)];
  const Eigen::Vector3d p1 = K1 * Eigen::Vector3d(x[0], x[1], 1);
  const Eigen::Vector3d p2 = K2 * Eigen::Vector3d(x[2], x[3], 1);
  const Eigen::Vector3d l2 = F * p1, l1 = F.transpose() * p2;
  return std::abs(p2.dot(l2)) / std::sqrt(l1.head<2>().squaredNorm() + l2.head<2>().squaredNorm());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// What `oanet synth --outlier-min/--outlier-max --noise-min/--noise-max` promise, measured as
// `oanet stats` measures real dumps: the labelled outlier share of each pair, and the median
// Sampson distance of the true matches (kMedianSampsonPerSigma σ for the octave mixture).
// Neither setting is the default, so ignoring the options fails.
TEST(Synth, OutlierRatioAndNoiseAreWhatTheOptionsSay) {
  for (const auto& [outliers, sigma] : {std::pair{0.6, 0.6}, std::pair{0.9, 1.5}}) {
    SynthOptions o = options(outliers, 2000);
    o.noise_min = o.noise_max = sigma;
    std::vector<double> distances;
    DumpStatisticsAccumulator stats(LossConfig{}.obj_geod_th, DataOptions{}.ratio_threshold);
    for (std::int64_t i = 0; i < 6; ++i) {
      const SyntheticPair pair = synthesize_pair_with_kinds(o, i);
      const PairRecord& r = pair.record;
      ASSERT_EQ(r.points, 2000);
      std::int64_t labelled_outliers = 0;
      for (std::int64_t k = 0; k < r.points; ++k) {
        labelled_outliers += !(r.ys[k] < 1e-4f);
        if (pair.kinds[k] == MatchKind::kTrue) distances.push_back(sampson_px(r, k));
      }
      // The few true matches whose coarse keypoints leave the band are the tolerance.
      EXPECT_NEAR(labelled_outliers / 2000.0, outliers, 0.015) << outliers << " pair " << i;
      stats.add(r);
    }
    EXPECT_NEAR(stats.result().outlier_ratio.p50, outliers, 0.015);
    EXPECT_NEAR(median(distances), kMedianSampsonPerSigma * sigma, 0.08 * sigma) << sigma;
  }
  SynthOptions exact = options(0.5, 500);
  exact.noise_min = exact.noise_max = 0;
  const SyntheticPair pair = synthesize_pair_with_kinds(exact, 0);
  for (std::int64_t k = 0; k < pair.record.points; ++k) {
    if (pair.kinds[k] == MatchKind::kTrue) {
      ASSERT_LT(sampson_px(pair.record, k), 2e-3) << k;
    }
  }
}

TEST(Synth, PairsDrawTheirOutlierRatioAndNoiseWithinTheRanges) {
  SynthOptions o = options(0, 1000);
  o.outlier_min = 0.55;
  o.outlier_max = 0.85;
  o.noise_min = 0.5;
  o.noise_max = 2.0;
  double lowest = 1, highest = 0;
  std::vector<double> pair_medians;
  for (std::int64_t i = 0; i < 20; ++i) {
    const SyntheticPair pair = synthesize_pair_with_kinds(o, i);
    double outliers = 0;
    std::vector<double> distances;
    for (std::int64_t k = 0; k < pair.record.points; ++k) {
      outliers += !(pair.record.ys[k] < 1e-4f);
      if (pair.kinds[k] == MatchKind::kTrue) distances.push_back(sampson_px(pair.record, k));
    }
    lowest = std::min(lowest, outliers / 1000);
    highest = std::max(highest, outliers / 1000);
    pair_medians.push_back(median(distances) / kMedianSampsonPerSigma);
  }
  EXPECT_GT(lowest, 0.55 - 0.015);
  EXPECT_LT(highest, 0.85 + 0.015);
  EXPECT_GT(highest - lowest, 0.15);  // drawn per pair, not fixed
  const auto [min_sigma, max_sigma] = std::minmax_element(pair_medians.begin(), pair_medians.end());
  // Each pair's median from ~100-300 true matches: ±25%.
  EXPECT_GT(*min_sigma, 0.5 * 0.75);
  EXPECT_LT(*max_sigma, 2.0 * 1.25);
  EXPECT_GT(*max_sigma / *min_sigma, 1.8);
}

// --near-line-min/--near-line-max: the share of the labelled inliers that are wrong matches near
// their lines, per pair; 0 gives labels that are all true matches.
TEST(Synth, NearLineShareOfTheInliersIsWhatTheOptionsSay) {
  for (const double share : {0.0, 0.5}) {
    SynthOptions o = options(0.6, 1000);
    o.near_line_min = o.near_line_max = share;
    for (std::int64_t i = 0; i < 4; ++i) {
      const SyntheticPair pair = synthesize_pair_with_kinds(o, i);
      double inliers = 0, near = 0;
      for (std::int64_t k = 0; k < pair.record.points; ++k) {
        if (!(pair.record.ys[k] < 1e-4f)) continue;
        ++inliers;
        near += pair.kinds[k] == MatchKind::kNearLine;
      }
      EXPECT_NEAR(near / inliers, share, 0.02) << share << " pair " << i;
    }
  }
  // The demo's easy set: no near-line matches at all.
  SynthOptions easy = easy_synth_options();
  easy.points = easy.min_points = 500;
  for (std::int64_t i = 0; i < 4; ++i)
    for (const MatchKind kind : synthesize_pair_with_kinds(easy, i).kinds)
      ASSERT_NE(kind, MatchKind::kNearLine) << i;
  SynthOptions bad = options(0.5);
  bad.near_line_min = 0.5;
  bad.near_line_max = 0.4;
  test::expect_error_naming([&] { bad.validate(); }, {"--near-line-min"});
}

TEST(Synth, GeometryIsConsistentAndCoordinatesAreNormalized) {
  for (std::int64_t i = 0; i < 8; ++i) {
    const PairRecord r = synthesize_pair(options(0.3), i);
    // R is a rotation and t a unit vector.
    double det = r.R[0] * (r.R[4] * r.R[8] - r.R[5] * r.R[7]) -
                 r.R[1] * (r.R[3] * r.R[8] - r.R[5] * r.R[6]) +
                 r.R[2] * (r.R[3] * r.R[7] - r.R[4] * r.R[6]);
    EXPECT_NEAR(det, 1.0, 1e-5);  // float32 storage
    EXPECT_NEAR(std::hypot(r.t[0], r.t[1], r.t[2]), 1.0, 1e-6);
    // The image is about 2c wide (c within ~1% of the centre); pixels = x·f + c fall inside it
    // (patch outliers near the border may carry a pixel of noise).
    for (std::int64_t k = 0; k < r.points; ++k) {
      const double u1 = r.xs[4 * k] * r.f1[0] + r.cx1, v2 = r.xs[4 * k + 3] * r.f2[1] + r.cy2;
      EXPECT_GT(u1, -1.0);
      EXPECT_LT(u1, 2.2 * r.cx1);
      EXPECT_GT(v2, -5.0);
      EXPECT_LT(v2, 2.2 * r.cy2 + 5);
    }
    // Focal lengths of 0.6-3 times the longer side.
    const double longer = 2 * std::max(r.cx1, r.cy1);
    EXPECT_GT(r.f1[0], 0.55 * longer);
    EXPECT_LT(r.f1[0], 3.1 * longer);
  }
}

// The laws of docs/data.md, measured on the Strecha training dumps: true matches have a median
// ratio of ~0.73 and are mutual ~73% of the time, wrong ones ~0.94 and ~21%, wrong ones near
// their lines in between; near-line matches are about 40% of the labelled inliers.
TEST(Synth, RatioAndMutualFollowTheMeasuredLawsOfEachKind) {
  std::array<std::vector<double>, 3> ratios;
  std::array<double, 3> mutual{}, count{};
  double near_line_inliers = 0, inliers = 0;
  for (std::int64_t i = 0; i < 10; ++i) {
    const SyntheticPair pair = synthesize_pair_with_kinds(options(0.6), i);
    for (std::int64_t k = 0; k < pair.record.points; ++k) {
      const auto kind = static_cast<std::size_t>(pair.kinds[k]);
      ratios[kind].push_back(pair.record.ratios[k]);
      mutual[kind] += pair.record.mutuals[k];
      count[kind] += 1;
      const bool inlier = pair.record.ys[k] < 1e-4f;
      inliers += inlier;
      near_line_inliers += inlier && pair.kinds[k] == MatchKind::kNearLine;
    }
  }
  const auto t = static_cast<std::size_t>(MatchKind::kTrue);
  const auto n = static_cast<std::size_t>(MatchKind::kNearLine);
  const auto w = static_cast<std::size_t>(MatchKind::kWrong);
  EXPECT_NEAR(median(ratios[t]), 0.73, 0.05);
  EXPECT_NEAR(median(ratios[n]), 0.90, 0.03);
  EXPECT_NEAR(median(ratios[w]), 0.94, 0.02);
  EXPECT_NEAR(mutual[t] / count[t], 0.73, 0.05);
  EXPECT_NEAR(mutual[n] / count[n], 0.37, 0.06);
  EXPECT_NEAR(mutual[w] / count[w], 0.21, 0.04);
  EXPECT_NEAR(near_line_inliers / inliers, 0.4, 0.08);
}

TEST(Synth, WritesAReadableDumpAndReportsProgress) {
  test::TempPath file(".h5");
  SynthOptions o = options(0.5, 200);
  o.min_points = 100;
  std::int64_t calls = 0, last = 0;
  write_synthetic_dataset(o, file.str(), [&](std::int64_t done, std::int64_t total) {
    ++calls;
    last = done;
    EXPECT_EQ(total, 4);
  });
  EXPECT_EQ(calls, 4);
  EXPECT_EQ(last, 4);
  Dataset d(file.str());
  ASSERT_EQ(d.size(), 4);
  for (std::int64_t i = 0; i < 4; ++i) {
    const Sample s = d.pair(i);
    EXPECT_GE(s.points, 100);
    EXPECT_LE(s.points, 200);
  }
  test::expect_error_naming(
      [&] {
        SynthOptions bad = o;
        bad.outlier_max = 1.0;
        bad.validate();
      },
      {"--outlier-max"});
  test::expect_error_naming(
      [&] {
        SynthOptions bad = o;
        bad.noise_min = 0.5;
        bad.noise_max = 0.2;
        bad.validate();
      },
      {"--noise-min", "--noise-max"});
}

// Issue #30: --pairs 1e9 ran for 35 minutes before failing, --points 1e9 ended in bad_alloc. The
// size is estimated before the first pair, and nothing is written.
TEST(Synth, ADataSetLargerThanTheMachineIsRefusedBeforeAnyPair) {
  test::TempPath file(".h5");
  for (const auto& [pairs, points] :
       {std::pair<std::int64_t, std::int64_t>{1000000000, 2000}, {4, 1000000000}}) {
    SynthOptions o = options(0.5, points);
    o.pairs = pairs;
    o.min_points = points;
    std::int64_t calls = 0;
    test::expect_error_naming(
        [&] {
          write_synthetic_dataset(o, file.str(), [&](std::int64_t, std::int64_t) { ++calls; });
        },
        {"--pairs " + std::to_string(pairs), "--points " + std::to_string(points),
         "give fewer --pairs or --points"});
    EXPECT_EQ(calls, 0);
    EXPECT_FALSE(std::filesystem::exists(file.str()));
  }
}

// The estimate is an upper bound of what is written (it is what the check compares).
TEST(Synth, TheSizeEstimateBoundsTheFile) {
  test::TempPath file(".h5");
  SynthOptions o = options(0.5, 300);
  o.pairs = 20;
  o.min_points = 300;
  write_synthetic_dataset(o, file.str(), {});
  const double bytes = static_cast<double>(std::filesystem::file_size(file.str()));
  const double estimate = dump_file_bytes(20, 300);
  EXPECT_LE(bytes, estimate);
  EXPECT_GT(bytes, 0.5 * estimate);
}

}  // namespace
}  // namespace oanet
