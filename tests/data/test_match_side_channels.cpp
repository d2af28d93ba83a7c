// match_side_channels: the ratio and mutual of matches another matcher made, by match_nearest's
// definitions: equal to match_nearest's own where the match is the nearest neighbour, and the
// generalisation (a closer descriptor exists: ratio > 1, not mutual) where it is not.
#include <gtest/gtest.h>

#include "host/data/sift_matching.h"
#include "tests/support/expect_error.h"
#include "tests/support/synthetic_views.h"

namespace oanet {
namespace {

TEST(MatchSideChannels, EqualMatchNearestOnItsOwnMatches) {
  const test::SyntheticViews v = test::synthetic_views(240, 180);
  const ImageFeatures a = extract_sift(v.image0, {}, "a");
  const ImageFeatures b = extract_sift(v.image1, {}, "b");
  const NearestMatches nearest = match_nearest(a, b);
  // Every third match only, so that the rows searched are a subset.
  std::vector<std::array<int, 2>> matches;
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < nearest.nearest.size(); i += 3) {
    matches.push_back({static_cast<int>(i), nearest.nearest[i]});
    which.push_back(i);
  }
  ASSERT_GT(matches.size(), 20u);
  const MatchSideChannels s = match_side_channels(a.descriptors, b.descriptors, matches);
  ASSERT_EQ(s.ratio.size(), matches.size());
  int mutual = 0;
  for (std::size_t m = 0; m < matches.size(); ++m) {
    EXPECT_EQ(s.ratio[m], nearest.ratio[which[m]]) << m;
    EXPECT_EQ(s.mutual[m], nearest.mutual[which[m]]) << m;
    mutual += s.mutual[m] > 0;
  }
  EXPECT_GT(mutual, 0);  // both flags occur
  EXPECT_LT(mutual, static_cast<int>(matches.size()));
}

TEST(MatchSideChannels, AMatchThatIsNotTheNearestHasARatioAboveOneAndIsNotMutual) {
  // 1-D "descriptors": image 1 {0, 10}, image 2 {1, 4, 9}.
  const cv::Mat d1 = (cv::Mat_<std::uint8_t>(2, 1) << 0, 10);
  const cv::Mat d2 = (cv::Mat_<std::uint8_t>(3, 1) << 1, 4, 9);
  const MatchSideChannels s = match_side_channels(d1, d2, {{0, 0}, {0, 1}, {1, 2}, {1, 0}});
  EXPECT_FLOAT_EQ(s.ratio[0], 1.f / 4);  // nearest 1, second 4
  EXPECT_FLOAT_EQ(s.ratio[1], 4.f / 1);  // d(0, 4) over the nearest other, 1
  EXPECT_FLOAT_EQ(s.ratio[2], 1.f / 6);
  EXPECT_FLOAT_EQ(s.ratio[3], 9.f / 1);
  EXPECT_EQ(s.mutual, (std::vector<float>{1, 0, 1, 0}));
  // uint8 and float descriptors give the same values (COLMAP stores uint8).
  cv::Mat f1, f2;
  d1.convertTo(f1, CV_32F);
  d2.convertTo(f2, CV_32F);
  EXPECT_EQ(match_side_channels(f1, f2, {{0, 1}}).ratio[0], s.ratio[1]);
  test::expect_error_naming([&] { match_side_channels(d1, d2, {{2, 0}}); }, {"(2, 0)", "beyond"});
  test::expect_error_naming(
      [&] {
        match_side_channels(d2, d1.rowRange(0, 1), {{0, 0}});
      },
      {"at least 2"});
}

}  // namespace
}  // namespace oanet
