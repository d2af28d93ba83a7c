// host/match/match_filters.h: use_ratio/use_mutual as given, or as the checkpoint was trained
// (0 where it stored nothing); a model whose side channels differ from what the options feed is
// refused, naming the file and the values to use; a stored value that is no option names the file
// and the key (issue #30: use_ratio 7 once said "use_ratio must be 0, 1 or 2" without the file).
#include <gtest/gtest.h>

#include "host/match/match_filters.h"
#include "tests/support/expect_error.h"

namespace oanet::test {
namespace {

Checkpoint checkpoint_with(int side_channels, int use_ratio, int use_mutual) {
  Checkpoint c;
  c.config.side_channels = side_channels;
  if (use_ratio >= 0) c.metadata.numbers["use_ratio"] = use_ratio;
  if (use_mutual >= 0) c.metadata.numbers["use_mutual"] = use_mutual;
  return c;
}

TEST(MatchFilters, UnsetValuesAreTheTrainedOnes) {
  const DataOptions o =
      match_filters(checkpoint_with(1, 2, 1), kFromCheckpoint, kFromCheckpoint, "m.h5");
  EXPECT_EQ(o.use_ratio, 2);
  EXPECT_EQ(o.use_mutual, 1);
  const DataOptions none =
      match_filters(checkpoint_with(0, -1, -1), kFromCheckpoint, kFromCheckpoint, "m.h5");
  EXPECT_EQ(none.use_ratio, 0);  // nothing stored: no filter, no side channel
  EXPECT_EQ(none.use_mutual, 0);
}

TEST(MatchFilters, GivenValuesWinWhenTheyFeedTheModelsSideChannels) {
  const DataOptions o = match_filters(checkpoint_with(1, 2, 0), 2, 1, "m.h5");  // filter on mutual
  EXPECT_EQ(o.use_ratio, 2);
  EXPECT_EQ(o.use_mutual, 1);
  const DataOptions swapped = match_filters(checkpoint_with(1, 2, 0), 0, 2, "m.h5");
  EXPECT_EQ(swapped.side_channels(), 1);  // one channel, whichever: the count is what must agree
}

TEST(MatchFilters, MismatchedSideChannelsNameTheFileAndWhatToUse) {
  expect_error_naming([] { match_filters(checkpoint_with(2, 2, 2), 1, kFromCheckpoint, "m.h5"); },
                      {"m.h5", "takes 2 side channel(s)", "use_ratio 1, use_mutual 2 feed 1",
                       "trained with use_ratio 2, use_mutual 2"});
  expect_error_naming([] { match_filters(checkpoint_with(0, -1, -1), 2, 0, "m.h5"); },
                      {"m.h5", "takes 0 side channel(s)", "0|1"});
  expect_error_naming([] { match_filters(checkpoint_with(1, -1, -1), 0, 0, "m.h5"); },
                      {"takes 1 side channel(s)", "the one it was trained with"});
  expect_error_naming([] { match_filters(checkpoint_with(0, -1, -1), 3, 0, "m.h5"); },
                      {"use_ratio must be 0 (ignore), 1 (filter) or 2 (side channel), got 3"});
}

TEST(MatchFilters, AStoredValueThatIsNoOptionNamesTheFileAndTheKey) {
  expect_error_naming(
      [] { match_filters(checkpoint_with(1, 7, 0), kFromCheckpoint, kFromCheckpoint, "m.h5"); },
      {"m.h5", "use_ratio", "is 7", "damaged"});
  Checkpoint fractional = checkpoint_with(0, 0, -1);
  fractional.metadata.numbers["use_mutual"] = 1.5;
  expect_error_naming(
      [&] { match_filters(fractional, kFromCheckpoint, kFromCheckpoint, "m.h5"); },
      {"m.h5", "use_mutual", "is 1.5"});
}

TEST(MatchFilters, AnOptionOverridesABadStoredValue) {
  const DataOptions o = match_filters(checkpoint_with(1, 7, 0), 2, kFromCheckpoint, "m.h5");
  EXPECT_EQ(o.use_ratio, 2);
}

}  // namespace
}  // namespace oanet::test
