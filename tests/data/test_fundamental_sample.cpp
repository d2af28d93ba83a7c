// The fundamental mode of the loader (host/data/fundamental_sample.h, Dataset with
// use_fundamental): pixel points rebuilt from f and c, per-image Hartley frames, virtual points on
// the F of those frames, the frames carried into the batch, and the errors for a dump without
// intrinsics.
#include <gtest/gtest.h>

#include <cmath>

#include "host/data/batching.h"
#include "host/data/dataset.h"
#include "host/data/dump_file.h"
#include "host/data/fundamental_sample.h"
#include "host/data/pose_labels.h"
#include "host/geometry/episym.h"
#include "host/geometry/fundamental.h"
#include "tests/data/small_pair.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::expect_error_naming;
using test::small_pair;

DataOptions fundamental(int use_ratio = 0) {
  DataOptions o;
  o.use_ratio = use_ratio;
  o.use_fundamental = true;
  return o;
}

TEST(FundamentalSample, IntrinsicsComeFromTheDumpsFocalLengthsAndPrincipalPoints) {
  PairRecord r = small_pair();
  r.f1 = {800, 810};
  r.f2 = {600, 620};
  r.cx1 = 320.5f;
  r.cy1 = 240;
  r.cx2 = 300;
  r.cy2 = 200.25f;
  const PairFrames f = pair_intrinsics(r, "p");
  const Matrix3x3 K1 = {800, 0, 320.5, 0, 810, 240, 0, 0, 1};
  const Matrix3x3 K2 = {600, 0, 300, 0, 620, 200.25, 0, 0, 1};
  EXPECT_EQ(f.K1, K1);
  EXPECT_EQ(f.K2, K2);
}

TEST(FundamentalSample, EverySampleCarriesTheIntrinsicsWhereTheDumpHasThem) {
  PairRecord r = small_pair();
  r.f1 = {800, 810};
  r.cx1 = 320.5f;
  ASSERT_TRUE(has_intrinsics(r));
  for (const DataOptions& mode : {DataOptions{}, fundamental()}) {
    const Sample s = make_sample(r, mode, 0, "p");
    ASSERT_TRUE(s.intrinsics.has_value());
    EXPECT_EQ(s.intrinsics->K1, pair_intrinsics(r, "p").K1);
    EXPECT_EQ(s.intrinsics->K2, pair_intrinsics(r, "p").K2);
  }
  // Without them the essential mode still loads the pair, with none.
  for (float bad : {0.0f, -1.0f, NAN}) {
    PairRecord without = r;
    without.f2[1] = bad;
    EXPECT_FALSE(has_intrinsics(without));
    EXPECT_FALSE(make_sample(without, {}, 0, "p").intrinsics.has_value());
  }
  PairRecord no_centre = r;
  no_centre.cy2 = INFINITY;
  EXPECT_FALSE(has_intrinsics(no_centre));
}

TEST(FundamentalSample, PointsAreHartleyNormalisedPixelsPerImage) {
  const PairRecord r = small_pair(80);
  const Sample s = make_sample(r, fundamental(), 0, "p");
  ASSERT_TRUE(s.frames.has_value());
  const PairFrames& f = *s.frames;
  for (int image = 0; image < 2; ++image) {
    double mx = 0, my = 0, distance = 0;
    for (std::int64_t i = 0; i < s.points; ++i) {
      const double x = s.xs[4 * i + 2 * image], y = s.xs[4 * i + 2 * image + 1];
      mx += x / s.points;
      my += y / s.points;
      distance += std::hypot(x, y) / s.points;
    }
    EXPECT_NEAR(mx, 0, 1e-6) << "image " << image + 1;
    EXPECT_NEAR(my, 0, 1e-6) << "image " << image + 1;
    EXPECT_NEAR(distance, std::sqrt(2.0), 1e-6) << "image " << image + 1;
  }
  // Each point is T·K·x of the dump's point: taken back, it is the dump's point.
  for (std::int64_t i = 0; i < s.points; ++i) {
    const auto pixel = unmap_point(f.T1, s.xs[4 * i], s.xs[4 * i + 1]);
    const auto x = unmap_point(f.K1, pixel[0], pixel[1]);
    EXPECT_NEAR(x[0], r.xs[4 * i], 1e-5);
    EXPECT_NEAR(x[1], r.xs[4 * i + 1], 1e-5);
    const auto expected = map_point(f.K2, r.xs[4 * i + 2], r.xs[4 * i + 3]);
    const auto hartley = map_point(f.T2, expected[0], expected[1]);
    EXPECT_NEAR(s.xs[4 * i + 2], hartley[0], 1e-5);
    EXPECT_NEAR(s.xs[4 * i + 3], hartley[1], 1e-5);
  }
  // The labels are the dump's (episym under the calibrated pose), untouched.
  EXPECT_EQ(s.ys, make_sample(r, {}, 0, "p").ys);
}

TEST(FundamentalSample, HartleyFramesAreOverThePointsThatPassTheFilter) {
  const PairRecord r = small_pair(80);
  const Sample all = make_sample(r, fundamental(0), 0, "p");
  const Sample kept = make_sample(r, fundamental(1), 0, "p");
  ASSERT_LT(kept.points, all.points);
  std::vector<double> pixels;
  for (std::int64_t i = 0; i < r.points; ++i) {
    if (!(r.ratios[i] < 0.8f)) continue;
    const auto p = map_point(kept.frames->K1, r.xs[4 * i], r.xs[4 * i + 1]);
    pixels.insert(pixels.end(), p.begin(), p.end());
  }
  const Matrix3x3 T1 = hartley_normalization(pixels.data(), kept.points);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(kept.frames->T1[k], T1[k], 1e-12 * std::abs(T1[k]) + 1e-15);
  EXPECT_NE(kept.frames->T1, all.frames->T1);
}

TEST(FundamentalSample, VirtualPointsLieOnTheFundamentalMatrixOfTheHartleyFrames) {
  const PairRecord r = small_pair(80);
  const Sample s = make_sample(r, fundamental(), 0, "p");
  std::array<double, 9> R{};
  for (int k = 0; k < 9; ++k) R[k] = r.R[k];
  const Matrix3x3 E = unit_essential(R, {r.t[0], r.t[1], r.t[2]});
  const Matrix3x3 F_n = network_fundamental_from_essential(E, *s.frames);
  std::vector<double> virt(s.virt.begin(), s.virt.end()), d(kVirtualPoints);
  episym(virt.data(), F_n.data(), kVirtualPoints, d.data(), 0.0);
  for (double v : d) EXPECT_LT(v, 1e-9);
  // The grid is corrected in the Hartley frames, where it spans the points: not the E's grid.
  EXPECT_NE(s.virt, make_sample(r, {}, 0, "p").virt);
  // And the dump's correspondences that are inliers satisfy F_n in those frames too.
  std::vector<double> xs(s.xs.begin(), s.xs.end()), dx(s.points);
  episym(xs.data(), F_n.data(), s.points, dx.data(), 0.0);
  for (std::int64_t i = 0; i < s.points; ++i) {
    if (s.ys[i] < 1e-6f) {
      EXPECT_LT(dx[i], 1e-3) << "inlier " << i;
    }
  }
}

TEST(FundamentalSample, TheBatchCarriesEachPairsFramesAndRejectsAMixedBatch) {
  const std::vector<Sample> samples = {make_sample(small_pair(60, 0), fundamental(), 0, "p"),
                                       make_sample(small_pair(40, 1), fundamental(), 1, "p")};
  const Batch b = make_batch(samples, 5);
  ASSERT_EQ(b.frames.size(), 2u);
  EXPECT_EQ(b.frames[0].T1, samples[0].frames->T1);
  EXPECT_EQ(b.frames[1].K2, samples[1].frames->K2);
  EXPECT_TRUE(make_batch({make_sample(small_pair(40, 1), {}, 1, "p")}, 5).frames.empty());
  expect_error_naming(
      [] {
        make_batch({make_sample(small_pair(60, 0), fundamental(), 0, "p"),
                    make_sample(small_pair(40, 1), {}, 1, "p")},
                   1);
      },
      {"pair 1", "fundamental mode"});
}

TEST(FundamentalSample, ADumpWithoutIntrinsicsIsAnErrorNamingFilePairAndField) {
  const test::TempPath path("no_intrinsics.h5");
  {
    DumpWriter writer(path.str());
    writer.append(small_pair(40, 0));
    PairRecord no_focal = small_pair(40, 1);
    no_focal.f2 = {0, 0};
    writer.append(no_focal);
    PairRecord no_centre = small_pair(40, 2);
    no_centre.cy1 = NAN;
    writer.append(no_centre);
    writer.commit();
  }
  const Dataset data(path.str(), fundamental());
  EXPECT_TRUE(data.pair(0).frames.has_value());
  expect_error_naming([&] { data.pair(1); }, {path.str(), "pair 1", "field 'f2s'", "fx is 0"});
  expect_error_naming([&] { data.pair(2); }, {path.str(), "pair 2", "field 'cy1s'"});
  // Essential mode does not need them.
  EXPECT_FALSE(Dataset(path.str()).pair(1).frames.has_value());
}

TEST(FundamentalSample, CoincidentPointsAreAnErrorNamingTheImage) {
  PairRecord r = small_pair(40);
  for (std::int64_t i = 0; i < r.points; ++i) {
    r.xs[4 * i + 2] = 0.1f;
    r.xs[4 * i + 3] = -0.2f;
  }
  expect_error_naming([&] { make_sample(r, fundamental(), 3, "f.h5: pair 3"); },
                      {"f.h5: pair 3", "field 'xs' (image 2)", "not all the same"});
}

}  // namespace
}  // namespace oanet
