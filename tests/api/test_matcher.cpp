// oanet::Matcher (api/include/oanet/matcher.h) in-process, through the shared library: the three
// inputs (images, features, correspondences) give the same answer for the same matches, and every
// error is a MatcherError naming the input.
#include <gtest/gtest.h>
#include <oanet/matcher.h>

#include <opencv2/imgcodecs.hpp>

#include "host/match/match_filters.h"
#include "host/match/match_pipeline.h"
#include "tests/support/exif_jpeg.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

class MatcherApi : public ::testing::Test {
 protected:
  void SetUp() override {
    views_ = synthetic_views(240, 180);
    ASSERT_TRUE(cv::imwrite(image0_.str(), views_.image0));
    ASSERT_TRUE(cv::imwrite(image1_.str(), views_.image1));
    write_tiny_checkpoint(checkpoint_.str());
    options_.checkpoint = checkpoint_.str();
    options_.device = "cpu";
    options_.features = 300;
  }
  CameraIntrinsics K() const { return {views_.fx, views_.fy, views_.cx, views_.cy}; }

  SyntheticViews views_;
  TempPath image0_{".png"}, image1_{".png"}, checkpoint_{".h5"};
  MatcherOptions options_;
};

void expect_matcher_error(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "expected MatcherError";
  } catch (const MatcherError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST_F(MatcherApi, ImagesAndTheirCorrespondencesGiveTheSameScores) {
  Matcher matcher(options_);
  EXPECT_NE(matcher.device().find("CPU"), std::string::npos);
  const MatchOutput a = matcher.match_images(image0_.str(), image1_.str(), K(), K());
  ASSERT_GE(a.matches.size(), 8u);
  EXPECT_TRUE(a.calibrated);
  Correspondences c;
  for (const Match& m : a.matches) {
    c.points0.push_back(a.keypoints0[static_cast<std::size_t>(m.index0)]);
    c.points1.push_back(a.keypoints1[static_cast<std::size_t>(m.index1)]);
  }
  const MatchOutput b = matcher.match_correspondences(c, K(), K());
  ASSERT_EQ(b.matches.size(), a.matches.size());
  for (std::size_t i = 0; i < a.matches.size(); ++i) {
    EXPECT_EQ(b.matches[i].logit, a.matches[i].logit) << i;
    EXPECT_EQ(b.matches[i].inlier, a.matches[i].inlier) << i;
  }
  EXPECT_EQ(a.E, b.E);
  EXPECT_EQ(a.inliers, b.inliers);
}

TEST_F(MatcherApi, FeaturesAreMatchedByNearestNeighbour) {
  Matcher matcher(options_);
  Features f0, f1;
  // 12 keypoints each; keypoint i of image 0 has the descriptor of keypoint 11 − i of image 1.
  for (int i = 0; i < 12; ++i) {
    f0.keypoints.push_back({static_cast<float>(10 * i), static_cast<float>(5 * i)});
    f1.keypoints.push_back({static_cast<float>(10 * i + 3), static_cast<float>(5 * i + 1)});
  }
  f0.descriptor_size = f1.descriptor_size = 12;
  f0.descriptors.assign(144, 0.f);
  f1.descriptors.assign(144, 0.f);
  for (int i = 0; i < 12; ++i) {
    f0.descriptors[static_cast<std::size_t>(i * 12 + i)] = 1;
    f1.descriptors[static_cast<std::size_t>((11 - i) * 12 + i)] = 1;
  }
  const MatchOutput out = matcher.match_features(f0, f1, K(), K());
  ASSERT_EQ(out.matches.size(), 12u);
  for (const Match& m : out.matches) EXPECT_EQ(m.index1, 11 - m.index0);
}

// match_images finds a K as `oanet match` does: given, else the photo's EXIF, else (an
// essential-mode model) the prior; a fundamental-mode model runs a pair without one on F alone.
TEST_F(MatcherApi, ImagesWithoutKTakeItFromExifOrThePrior) {
  Matcher essential(options_);
  MatchOutput out = essential.match_images(image0_.str(), image1_.str(), K());
  EXPECT_EQ(out.k_source0, "given");
  EXPECT_EQ(out.k_source1, "prior");  // a PNG: no EXIF
  EXPECT_TRUE(out.calibrated);
  out = essential.match_images(image0_.str(), image1_.str());
  EXPECT_EQ(out.k_source0, "prior");
  EXPECT_EQ(out.k_source1, "prior");
  ExifTags tags;
  tags.focal35 = 36;  // f = max(w, h)
  TempPath jpeg0(".jpg"), jpeg1(".jpg");
  write_jpeg_with_exif(jpeg0.str(), views_.image0, tags);
  write_jpeg_with_exif(jpeg1.str(), views_.image1, tags);
  out = essential.match_images(jpeg0.str(), jpeg1.str());
  EXPECT_EQ(out.k_source0, "exif");
  EXPECT_EQ(out.k_source1, "exif");
  EXPECT_TRUE(out.calibrated);
  ImageView view0{views_.image0.data, views_.image0.cols, views_.image0.rows,
                  views_.image0.channels()};
  ImageView view1{views_.image1.data, views_.image1.cols, views_.image1.rows,
                  views_.image1.channels()};
  out = essential.match_images(view0, view1);
  EXPECT_EQ(out.k_source0, "prior");  // in memory: no EXIF
  EXPECT_EQ(out.k_source1, "prior");

  TempPath fundamental_checkpoint(".h5");
  write_tiny_checkpoint(fundamental_checkpoint.str(), 0, -1, -1, /*fundamental=*/true);
  MatcherOptions o = options_;
  o.checkpoint = fundamental_checkpoint.str();
  Matcher fundamental(o);
  out = fundamental.match_images(image0_.str(), image1_.str());
  EXPECT_EQ(out.k_source0, "none");
  EXPECT_EQ(out.k_source1, "none");
  EXPECT_FALSE(out.calibrated);
}

TEST_F(MatcherApi, ErrorsAreMatcherErrorsNamingTheInput) {
  MatcherOptions bad = options_;
  bad.precision = "double";
  expect_matcher_error([&] { Matcher m(bad); }, "MatcherOptions::precision: double");
  bad = options_;
  bad.device = "gpu";
  expect_matcher_error([&] { Matcher m(bad); },
                       "MatcherOptions::device: must be auto, vulkan or cpu, got 'gpu'");
  bad = options_;
  bad.ransac_probability = 1;
  expect_matcher_error([&] { Matcher m(bad); },
                       "MatcherOptions::ransac_probability: the RANSAC probability is 1");
  Matcher matcher(options_);
  expect_matcher_error([&] { matcher.match_images("/nonexistent.png", image1_.str(), K(), K()); },
                       "/nonexistent.png");
  Correspondences few;
  few.points0.assign(5, Point2{1, 2});
  few.points1.assign(5, Point2{3, 4});
  expect_matcher_error([&] { matcher.match_correspondences(few, K(), K()); }, "only 5");
}

// The defaults are `oanet match`'s: the definitions its options are bound to.
TEST(MatcherOptionsDefaults, AreTheDefinitionsOanetMatchBindsItsOptionsTo) {
  const MatcherOptions o;
  const MatchSettings match;
  EXPECT_EQ(o.device, "auto");
  EXPECT_EQ(o.features, match.sift.features);
  EXPECT_EQ(o.max_size, match.sift.max_size);
  EXPECT_EQ(o.use_ratio, kFromCheckpoint);
  EXPECT_EQ(o.use_mutual, kFromCheckpoint);
  EXPECT_EQ(o.ransac, match.ransac);
  EXPECT_EQ(o.ransac_threshold, match.ransac_options.threshold);
  EXPECT_EQ(o.ransac_probability, match.ransac_options.probability);
  EXPECT_EQ(o.ransac_iterations, match.ransac_options.iterations);
  EXPECT_TRUE(o.checkpoint.empty());
  EXPECT_TRUE(o.precision.empty());
}

}  // namespace
}  // namespace oanet::test
