// Dataset options, collate-style batching, virtual correspondences and the resumable sampler.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "host/data/batching.h"
#include "host/data/dataset.h"
#include "host/data/dump_file.h"
#include "host/data/epoch_sampler.h"
#include "host/data/pose_labels.h"
#include "host/data/virtual_points.h"
#include "tests/data/small_pair.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::expect_error_naming;
using test::small_pair;
using test::TempPath;

TEST(DatasetOptions, FiltersAndSideChannelsFollowThePublishedLoader) {
  PairRecord r = small_pair(100);
  for (int i = 0; i < 100; ++i) {
    r.ratios[i] = i < 80 ? 0.5f : (i == 80 ? 0.8f : 0.95f);  // kept for i < 80 (0.8 is not)
    r.mutuals[i] = (i % 2 == 0) ? 1.f : 0.f;                 // even points are mutual
  }
  const Sample none = make_sample(r, {0, 0}, 0, "p");
  EXPECT_EQ(none.points, 100);
  EXPECT_EQ(none.side_channels, 0);
  EXPECT_EQ(none.xs, r.xs);

  const Sample ratio = make_sample(r, {1, 0}, 0, "p");
  EXPECT_EQ(ratio.points, 80);
  EXPECT_EQ(ratio.ys[79], r.ys[79]);

  const Sample mutual = make_sample(r, {0, 1}, 0, "p");
  EXPECT_EQ(mutual.points, 50);
  EXPECT_EQ(mutual.xs[4], r.xs[8]);  // second kept point is point 2

  const Sample sides = make_sample(r, {2, 2}, 0, "p");
  ASSERT_EQ(sides.side_channels, 2);
  EXPECT_EQ(sides.sides[2 * 3], r.ratios[3]);  // order [ratio, mutual]
  EXPECT_EQ(sides.sides[2 * 3 + 1], r.mutuals[3]);

  const Sample ratio_filter_mutual_side = make_sample(r, {1, 2}, 0, "p");
  EXPECT_EQ(ratio_filter_mutual_side.points, 80);
  EXPECT_EQ(ratio_filter_mutual_side.side_channels, 1);
  EXPECT_EQ(ratio_filter_mutual_side.sides[1], r.mutuals[1]);
}

TEST(DatasetOptions, TooFewPointsAfterTheFilterAndBadOptionsAreErrors) {
  PairRecord r = small_pair(64);
  std::fill(r.ratios.begin(), r.ratios.end(), 0.9f);
  r.ratios[0] = 0.1f;
  expect_error_naming(
      [&] {
        make_sample(r, {1, 0}, 3, "f.h5: pair 3");
      },
      {"f.h5: pair 3", "'xs'", "only 1 of 64", "ratio"});
  expect_error_naming([&] { DataOptions{3, 0}.validate(); }, {"use_ratio", "3"});
  expect_error_naming([&] { DataOptions{0, -1}.validate(); }, {"use_mutual", "-1"});
}

TEST(VirtualPoints, GridIsCorrectedOntoTheTrueEssentialMatrix) {
  // A fixed moderate pose (10° about y, sideways motion), not a synthetic pair's: how far the
  // grid moves depends on E, and the generator's poses are free to change.
  const double a = 10.0 * std::numbers::pi / 180;
  const std::array<double, 9> R = {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0,
                                   std::cos(a)};
  const std::array<double, 9> E = unit_essential(R, {1.0, 0.0, 0.1});
  const std::vector<float> virt = virtual_correspondences(E);
  ASSERT_EQ(virt.size(), static_cast<std::size_t>(kVirtualPoints) * 4);
  std::vector<float> d(kVirtualPoints);
  episym_labels(virt.data(), kVirtualPoints, E, d.data());
  // The correction is exact up to float32 storage of the points: episym ~ (1e-7)² per unit.
  for (float v : d) EXPECT_LT(v, 1e-9f);
  // The points stay near their grid positions: correction moves each by the distance to E's
  // variety, far less than the 0.1 spacing for most points.
  int near = 0;
  for (int k = 0; k < kVirtualPoints; ++k) {
    const double gx = -1.0 + 0.1 * (k % 20), gy = -1.0 + 0.1 * (k / 20);
    near += std::hypot(virt[4 * k] - gx, virt[4 * k + 1] - gy) < 0.1;
  }
  EXPECT_GT(near, kVirtualPoints / 2);
}

TEST(Batching, CropsToTheSmallestPairWithoutReplacementAndNeverPads) {
  std::vector<Sample> samples = {make_sample(small_pair(60, 0), {2, 0}, 0, "p"),
                                 make_sample(small_pair(40, 1), {2, 0}, 1, "p"),
                                 make_sample(small_pair(50, 2), {2, 0}, 2, "p")};
  const Batch b = make_batch(samples, 1234);
  EXPECT_EQ(b.batch, 3);
  EXPECT_EQ(b.points, 40);
  EXPECT_EQ(b.side_channels, 1);
  EXPECT_EQ(b.xs.size(), 3u * 40 * 4);
  EXPECT_EQ(b.ys.size(), 3u * 40);
  EXPECT_EQ(b.sides.size(), 3u * 40);
  EXPECT_EQ(b.Rs.size(), 27u);
  EXPECT_EQ(b.ts.size(), 9u);
  EXPECT_EQ(b.virt.size(), 3u * kVirtualPoints * 4);
  // The smallest pair is unchanged; the others are distinct rows of their own pair, and xs, ys
  // and sides are cropped with the same indices.
  EXPECT_TRUE(std::equal(samples[1].xs.begin(), samples[1].xs.end(), b.xs.begin() + 40 * 4));
  for (int s : {0, 2}) {
    std::set<std::int64_t> rows;
    for (int j = 0; j < 40; ++j) {
      const float* x = &b.xs[(s * 40 + j) * 4];
      std::int64_t found = -1;
      for (std::int64_t i = 0; i < samples[s].points; ++i)
        if (std::equal(x, x + 4, samples[s].xs.begin() + 4 * i)) found = i;
      ASSERT_GE(found, 0);
      rows.insert(found);
      EXPECT_EQ(b.ys[s * 40 + j], samples[s].ys[found]);
      EXPECT_EQ(b.sides[s * 40 + j], samples[s].sides[found]);
    }
    EXPECT_EQ(rows.size(), 40u);  // without replacement
  }
  // Same seed, same crop; another seed, another crop.
  EXPECT_EQ(make_batch(samples, 1234).xs, b.xs);
  EXPECT_NE(make_batch(samples, 99).xs, b.xs);
}

TEST(Batching, MixedSideChannelsAreAnError) {
  std::vector<Sample> samples = {make_sample(small_pair(60, 0), {2, 0}, 0, "p"),
                                 make_sample(small_pair(40, 1), {0, 0}, 1, "p")};
  expect_error_naming([&] { make_batch(samples, 1); }, {"pair 1", "side channels"});
}

TEST(EpochSampler, EveryEpochIsAPermutationAndOrdersDiffer) {
  EpochSampler s(10, 42);
  std::vector<std::int64_t> first, second;
  for (int k = 0; k < 4; ++k) {  // 4 + 4 + 2 (short last batch), then the next epoch
    const SampledBatch b = s.next(4);
    EXPECT_EQ(b.epoch, k < 3 ? 0 : 1);
    (k < 3 ? first : second)
        .insert((k < 3 ? first : second).end(), b.indices.begin(), b.indices.end());
  }
  std::vector<std::int64_t> sorted = first;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(sorted[i], i);
  EXPECT_EQ(second.size(), 4u);
  EXPECT_NE(s.epoch_order(0), s.epoch_order(1));
  EXPECT_NE(EpochSampler(10, 43).epoch_order(0), s.epoch_order(0));
}

TEST(EpochSampler, ResumeContinuesExactlyWithTheSameCrops) {
  EpochSampler uninterrupted(13, 5);
  std::vector<SampledBatch> expected;
  for (int k = 0; k < 12; ++k) expected.push_back(uninterrupted.next(3));

  EpochSampler first(13, 5);
  for (int k = 0; k < 7; ++k) first.next(3);
  const SamplerState saved = first.state();
  EpochSampler resumed(13, 999);  // the seed comes from the saved state
  resumed.restore(saved);
  for (int k = 7; k < 12; ++k) {
    const SampledBatch b = resumed.next(3);
    EXPECT_EQ(b.indices, expected[k].indices) << "batch " << k;
    EXPECT_EQ(b.crop_seed, expected[k].crop_seed) << "batch " << k;
    EXPECT_EQ(b.epoch, expected[k].epoch);
  }
  expect_error_naming([&] { resumed.restore({5, 0, 14}); }, {"position 14", "13 pairs"});
}

}  // namespace
}  // namespace oanet
