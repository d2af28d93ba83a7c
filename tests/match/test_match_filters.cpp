// The side channels `oanet match` and `eval` feed a checkpoint (host/match/match_filters.h): the
// values `oanet train` stored in its metadata, unless options override them. A stored value that
// is no option (issue #30: use_ratio 7 said "use_ratio must be 0, 1 or 2" without the file).
#include <gtest/gtest.h>

#include "host/match/match_filters.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

Checkpoint trained_with(double use_ratio, double use_mutual, int side_channels) {
  Checkpoint c;
  c.config.side_channels = side_channels;
  c.metadata.numbers["use_ratio"] = use_ratio;
  c.metadata.numbers["use_mutual"] = use_mutual;
  return c;
}

TEST(MatchFilters, TheStoredValuesAreUsed) {
  const DataOptions o =
      match_filters(trained_with(2, 0, 1), kFromCheckpoint, kFromCheckpoint, "m.h5");
  EXPECT_EQ(o.use_ratio, 2);
  EXPECT_EQ(o.use_mutual, 0);
}

TEST(MatchFilters, AStoredValueThatIsNoOptionNamesTheFileAndTheKey) {
  test::expect_error_naming(
      [] { match_filters(trained_with(7, 0, 1), kFromCheckpoint, kFromCheckpoint, "m.h5"); },
      {"m.h5", "use_ratio", "is 7", "damaged"});
  test::expect_error_naming(
      [] { match_filters(trained_with(0, 1.5, 0), kFromCheckpoint, kFromCheckpoint, "m.h5"); },
      {"m.h5", "use_mutual", "is 1.5"});
}

TEST(MatchFilters, AnOptionOverridesABadStoredValue) {
  const DataOptions o = match_filters(trained_with(7, 0, 1), 2, kFromCheckpoint, "m.h5");
  EXPECT_EQ(o.use_ratio, 2);
}

}  // namespace
}  // namespace oanet
