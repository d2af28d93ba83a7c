// host/match/putative_matches.h: every keypoint of image 0 joined to its nearest neighbour in
// image 1 with the ratio and mutual flag of the published dump, and the checks of matches given
// from outside (lengths, indices in range, finite coordinates and ratios), naming the field.
#include <gtest/gtest.h>

#include <cmath>

#include "host/match/putative_matches.h"
#include "tests/support/expect_error.h"

namespace oanet::test {
namespace {

// |rows| one-dimensional descriptors, padded to the 128 values of SIFT with zeros.
ImageFeatures features(const std::vector<float>& values) {
  ImageFeatures f;
  f.descriptors = cv::Mat::zeros(static_cast<int>(values.size()), 128, CV_32F);
  for (std::size_t i = 0; i < values.size(); ++i) {
    f.points.emplace_back(static_cast<float>(i), 2.0f * static_cast<float>(i));
    f.descriptors.at<float>(static_cast<int>(i), 0) = values[i];
  }
  return f;
}

TEST(PutativeMatches, NearestNeighboursWithRatioAndMutual) {
  const ImageFeatures image0 = features({0.0f, 10.0f, 10.4f});
  const ImageFeatures image1 = features({10.0f, 0.5f, 30.0f});
  const PutativeMatches m = nearest_neighbour_matches(image0, image1);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.index0, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(m.index1, (std::vector<int>{1, 0, 0}));
  EXPECT_EQ(m.keypoints0, image0.points);
  EXPECT_EQ(m.keypoints1, image1.points);
  ASSERT_EQ(m.ratio.size(), 3u);
  EXPECT_NEAR(m.ratio[0], 0.5 / 10.0, 1e-6);  // nearest 0.5, second 10
  EXPECT_NEAR(m.ratio[1], 0.0 / 9.5, 1e-6);
  EXPECT_NEAR(m.ratio[2], 0.4 / 9.9, 1e-6);
  // Image 1's keypoint 0 (10.0) is nearest to image 0's keypoint 1, not 2; keypoint 1 (0.5) to 0.
  EXPECT_EQ(m.mutual, (std::vector<float>{1, 1, 0}));
  EXPECT_NO_THROW(check_putative_matches(m, "pair"));
}

TEST(PutativeMatches, ChecksNameTheFieldOfAMalformedMatch) {
  PutativeMatches good = nearest_neighbour_matches(features({0, 1}), features({0, 1}));
  PutativeMatches m = good;
  m.index1.pop_back();
  expect_error_naming([&] { check_putative_matches(m, "pair 3"); },
                      {"pair 3", "field index1", "1 entries for 2 matches"});
  m = good;
  m.ratio.push_back(1);
  expect_error_naming([&] { check_putative_matches(m, "pair 3"); }, {"field ratio"});
  m = good;
  m.mutual = {1};
  expect_error_naming([&] { check_putative_matches(m, "pair 3"); }, {"field mutual"});
  m = good;
  m.index1[1] = 2;
  expect_error_naming([&] { check_putative_matches(m, "pair 3"); },
                      {"field index1", "match 1 refers to keypoint 2 of 2"});
  m = good;
  m.index0[0] = -1;
  expect_error_naming([&] { check_putative_matches(m, "pair 3"); }, {"field index0"});
  m = good;
  m.keypoints1[0].y = NAN;
  expect_error_naming([&] { check_putative_matches(m, "pair 3"); },
                      {"field keypoints1", "point 0 is not finite"});
  m = good;
  m.ratio[1] = INFINITY;
  expect_error_naming([&] { check_putative_matches(m, "pair 3"); },
                      {"field ratio", "match 1 is not finite"});
  m = good;
  m.ratio.clear();
  m.mutual.clear();  // side information not known: allowed
  EXPECT_NO_THROW(check_putative_matches(m, "pair 3"));
}

}  // namespace
}  // namespace oanet::test
