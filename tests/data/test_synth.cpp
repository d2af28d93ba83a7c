// `oanet synth` data: reproducible, the requested outlier fractions, labels from the true pose,
// and ratio/mutual values that carry information about correctness.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <utility>

#include "host/data/dataset.h"
#include "host/data/dump_file.h"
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

TEST(Synth, LabelFractionsFollowTheRequestedOutlierRange) {
  for (double outliers : {0.1, 0.5, 0.95}) {
    for (std::int64_t i = 0; i < 4; ++i) {
      const PairRecord r = synthesize_pair(options(outliers), i);
      ASSERT_EQ(r.points, 1000);
      int positive = 0;
      for (float y : r.ys) positive += y < 1e-4f;
      const double inlier_fraction = positive / 1000.0;
      // True matches are labelled inliers (noise ≤ 1.5 px is far below the threshold's ~7 px);
      // a few mismatches fall near their epipolar line by chance, as in real data.
      EXPECT_GE(inlier_fraction, 1 - outliers - 0.01) << outliers << " pair " << i;
      EXPECT_LE(inlier_fraction, 1 - outliers + 0.08) << outliers << " pair " << i;
    }
  }
}

TEST(Synth, GeometryIsConsistentAndCoordinatesAreNormalized) {
  const PairRecord r = synthesize_pair(options(0.3), 0);
  // R is a rotation and t a unit vector.
  double det = r.R[0] * (r.R[4] * r.R[8] - r.R[5] * r.R[7]) -
               r.R[1] * (r.R[3] * r.R[8] - r.R[5] * r.R[6]) +
               r.R[2] * (r.R[3] * r.R[7] - r.R[4] * r.R[6]);
  EXPECT_NEAR(det, 1.0, 1e-5);  // float32 storage
  EXPECT_NEAR(std::hypot(r.t[0], r.t[1], r.t[2]), 1.0, 1e-6);
  // Pixels = x·f + c fall inside a plausible image (at most 1920 px): |x| < 1920 / f.
  for (std::int64_t i = 0; i < r.points; ++i) {
    const double u1 = r.xs[4 * i] * r.f1[0] + r.cx1, v2 = r.xs[4 * i + 3] * r.f2[1] + r.cy2;
    EXPECT_GT(u1, -1.0);
    EXPECT_LT(u1, 1921.0);
    EXPECT_GT(v2, -5.0);  // patch outliers near the border may carry a pixel of noise
    EXPECT_LT(v2, 1925.0);
  }
  EXPECT_GT(r.f1[0], 400.0f);
  EXPECT_LT(r.f1[0], 3100.0f);
}

TEST(Synth, RatioAndMutualCorrelateWithCorrectness) {
  double ratio_in = 0, ratio_out = 0, mutual_in = 0, mutual_out = 0, n_in = 0, n_out = 0;
  for (std::int64_t i = 0; i < 4; ++i) {
    const PairRecord r = synthesize_pair(options(0.6), i);
    for (std::int64_t k = 0; k < r.points; ++k) {
      const bool inlier = r.ys[k] < 1e-4f;
      (inlier ? ratio_in : ratio_out) += r.ratios[k];
      (inlier ? mutual_in : mutual_out) += r.mutuals[k];
      (inlier ? n_in : n_out) += 1;
    }
  }
  EXPECT_LT(ratio_in / n_in + 0.2, ratio_out / n_out);
  EXPECT_GT(mutual_in / n_in, mutual_out / n_out + 0.3);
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
