// Several training files at once: --data PATH:WEIGHT parsing, draws in proportion to the weights,
// one file being exactly the single-file epoch order, and exact resume from MixtureState.
#include <gtest/gtest.h>

#include <array>
#include <set>

#include "base/error.h"
#include "host/data/data_mixture.h"
#include "host/data/epoch_sampler.h"

namespace oanet {
namespace {

TEST(DataSource, ParsesPathAndOptionalWeight) {
  const DataSource plain = parse_data_source("real.h5");
  EXPECT_EQ(plain.path, "real.h5");
  EXPECT_EQ(plain.weight, 1.0);
  const DataSource weighted = parse_data_source("/data/real.h5:3");
  EXPECT_EQ(weighted.path, "/data/real.h5");
  EXPECT_EQ(weighted.weight, 3.0);
  EXPECT_EQ(parse_data_source("a:b/c.h5").path, "a:b/c.h5");  // a colon inside the path
  EXPECT_EQ(parse_data_source("c.h5:0.25").weight, 0.25);
  for (const char* bad : {"c.h5:0", "c.h5:-1", "c.h5:inf", "c.h5:nan"})
    EXPECT_THROW(parse_data_source(bad), Error) << bad;
}

TEST(MixtureSampler, OneFileIsTheEpochSampler) {
  MixtureSampler mixture({11}, {2.0}, 7);
  EpochSampler single(11, 7);
  for (int step = 0; step < 9; ++step) {
    const MixtureBatch a = mixture.next(4);
    const SampledBatch b = single.next(4);
    ASSERT_EQ(a.pairs.size(), b.indices.size()) << "step " << step;  // short last batch kept
    EXPECT_EQ(a.crop_seed, b.crop_seed);
    for (std::size_t i = 0; i < a.pairs.size(); ++i) {
      EXPECT_EQ(a.pairs[i].source, 0);
      EXPECT_EQ(a.pairs[i].index, b.indices[i]);
    }
  }
}

TEST(MixtureSampler, DrawsFilesInProportionToTheirWeights) {
  MixtureSampler mixture({5, 40}, {3.0, 1.0}, 3);
  std::array<int, 2> counts{};
  std::array<std::set<std::int64_t>, 2> seen;
  const int batches = 1000, batch = 8;
  for (int b = 0; b < batches; ++b) {
    const MixtureBatch drawn = mixture.next(batch);
    ASSERT_EQ(drawn.pairs.size(), std::size_t(batch));  // always full with several files
    for (const MixtureIndex& p : drawn.pairs) {
      ++counts[static_cast<std::size_t>(p.source)];
      seen[static_cast<std::size_t>(p.source)].insert(p.index);
    }
  }
  // 8000 draws at p = 0.75: the standard deviation of the share is 0.0048.
  EXPECT_NEAR(counts[0] / double(batches * batch), 0.75, 0.02);
  EXPECT_EQ(seen[0].size(), 5u);  // each file cycles through all of its pairs
  EXPECT_EQ(seen[1].size(), 40u);
  // Each file's pairs come in that file's epochs: file 0's first 5 draws are a permutation.
  MixtureSampler again({5, 40}, {3.0, 1.0}, 3);
  std::set<std::int64_t> first_epoch;
  while (first_epoch.size() < 5) {
    for (const MixtureIndex& p : again.next(1).pairs) {
      if (p.source == 0) {
        ASSERT_TRUE(first_epoch.insert(p.index).second) << "repeated early";
      }
    }
  }
}

TEST(MixtureSampler, ResumesExactly) {
  MixtureSampler full({7, 13, 3}, {1.0, 2.0, 0.5}, 11);
  MixtureSampler stopped({7, 13, 3}, {1.0, 2.0, 0.5}, 11);
  for (int b = 0; b < 6; ++b) {
    full.next(5);
    stopped.next(5);
  }
  MixtureSampler resumed({7, 13, 3}, {1.0, 2.0, 0.5}, 11);
  resumed.restore(stopped.state());
  for (int b = 0; b < 10; ++b) {
    const MixtureBatch a = full.next(5), c = resumed.next(5);
    EXPECT_EQ(a.crop_seed, c.crop_seed);
    ASSERT_EQ(a.pairs.size(), c.pairs.size());
    for (std::size_t i = 0; i < a.pairs.size(); ++i) {
      EXPECT_EQ(a.pairs[i].source, c.pairs[i].source);
      EXPECT_EQ(a.pairs[i].index, c.pairs[i].index);
    }
  }
  MixtureSampler two({7, 13}, {1.0, 2.0}, 11);
  EXPECT_THROW(two.restore(stopped.state()), Error);  // three files' state, two files
}

}  // namespace
}  // namespace oanet
