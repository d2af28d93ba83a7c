// parallel::shard_of and make_moments_global on one rank (the multi-rank paths run under mpirun in
// test_data_parallel.cpp).
#include <gtest/gtest.h>

#include "host/parallel/data_parallel_backend.h"
#include "host/parallel/global_moments.h"

namespace oanet::parallel {
namespace {

Batch numbered_batch(std::int64_t samples, std::int64_t points) {
  Batch b;
  b.batch = samples;
  b.points = points;
  b.side_channels = 1;
  for (std::int64_t i = 0; i < samples * points * 4; ++i) b.xs.push_back(float(i));
  for (std::int64_t i = 0; i < samples * points; ++i) b.ys.push_back(float(i));
  b.sides = b.ys;
  for (std::int64_t i = 0; i < samples * 9; ++i) b.Rs.push_back(float(i));
  for (std::int64_t i = 0; i < samples * 3; ++i) b.ts.push_back(float(i));
  for (std::int64_t i = 0; i < samples * kVirtualPoints * 4; ++i) b.virt.push_back(float(i));
  return b;
}

TEST(Shards, EachRankTakesItsContiguousEqualPartOfEveryField) {
  const Batch b = numbered_batch(6, 5);
  const Batch s = shard_of(b, 1, 3);  // samples 2 and 3
  EXPECT_EQ(s.batch, 2);
  EXPECT_EQ(s.points, 5);
  EXPECT_EQ(s.xs.front(), 2 * 5 * 4);
  EXPECT_EQ(s.xs.size(), 2u * 5 * 4);
  EXPECT_EQ(s.ys.front(), 2 * 5);
  EXPECT_EQ(s.sides, s.ys);
  EXPECT_EQ(s.Rs.front(), 2 * 9);
  EXPECT_EQ(s.ts.back(), 4 * 3 - 1);
  EXPECT_EQ(s.virt.size(), 2u * kVirtualPoints * 4);
  EXPECT_TRUE(s.frames.empty());
}

TEST(Shards, ABatchThatDoesNotSplitEquallyIsAnError) {
  EXPECT_THROW(shard_of(numbered_batch(5, 3), 0, 2), Error);
}

TEST(GlobalMoments, OneRankKeepsItsOwnStatistics) {
  SingleRank one;
  std::vector<double> mean{1.5, -2}, var{0.25, 3};
  make_moments_global(one, mean, var, "test");
  EXPECT_EQ(mean, (std::vector<double>{1.5, -2}));
  EXPECT_EQ(var, (std::vector<double>{0.25, 3}));
}

}  // namespace
}  // namespace oanet::parallel
