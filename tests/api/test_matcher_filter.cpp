// oanet::Matcher::filter (the network alone on the caller's correspondences, one pair or a batch)
// and match_images on pixels in memory: each gives what the pipeline's other entries give for the
// same inputs, and bad inputs are MatcherErrors naming them.
#include <gtest/gtest.h>
#include <oanet/matcher.h>

#include <cmath>
#include <functional>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

class MatcherFilter : public ::testing::Test {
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

  // The rows of |out|'s matches as a FilterInput with both intrinsics.
  FilterInput rows_of(const MatchOutput& out) const {
    FilterInput in;
    for (const Match& m : out.matches) {
      const Point2 a = out.keypoints0[static_cast<std::size_t>(m.index0)];
      const Point2 b = out.keypoints1[static_cast<std::size_t>(m.index1)];
      in.xy.insert(in.xy.end(), {a.x, a.y, b.x, b.y});
    }
    in.K0 = in.K1 = K();
    return in;
  }

  SyntheticViews views_;
  TempPath image0_{".png"}, image1_{".png"}, checkpoint_{".h5"};
  MatcherOptions options_;
};

void expect_error(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "expected MatcherError";
  } catch (const MatcherDeviceError& e) {
    ADD_FAILURE() << "an input error thrown as a device error: " << e.what();
  } catch (const MatcherError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

void expect_same_outputs(const FilterOutput& a, const FilterOutput& b) {
  EXPECT_EQ(a.logits, b.logits);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.inlier, b.inlier);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.E, b.E);
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.R, b.R);
  EXPECT_EQ(a.t, b.t);
}

TEST_F(MatcherFilter, FilterScoresTheRowsAsTheImagePipelineDoes) {
  Matcher matcher(options_);
  EXPECT_TRUE(matcher.side_channels().empty());
  EXPECT_EQ(matcher.checkpoint(), checkpoint_.str());
  const MatchOutput a = matcher.match_images(image0_.str(), image1_.str(), K(), K());
  EXPECT_GT(a.timings.features, 0);
  EXPECT_GT(a.timings.network, 0);
  const FilterOutput f = matcher.filter(rows_of(a));
  ASSERT_EQ(f.logits.size(), a.matches.size());
  for (std::size_t i = 0; i < f.logits.size(); ++i) {
    EXPECT_EQ(f.logits[i], a.matches[i].logit) << i;
    EXPECT_EQ(f.weights[i], a.matches[i].weight) << i;
    EXPECT_EQ(f.inlier[i], a.matches[i].inlier) << i;
  }
  EXPECT_EQ(f.inliers, a.inliers);
  EXPECT_TRUE(f.calibrated);
  EXPECT_EQ(f.E, a.E);
  EXPECT_EQ(f.F, a.F);
  EXPECT_EQ(f.pose_ok, a.pose_ok);
  EXPECT_EQ(f.R, a.R);
  EXPECT_GT(f.timings.network, 0);
  EXPECT_TRUE(f.ransac_inlier.empty());
}

TEST_F(MatcherFilter, ImagesInMemoryMatchAsTheirFiles) {
  Matcher matcher(options_);
  const MatchOutput files = matcher.match_images(image0_.str(), image1_.str(), K(), K());
  const cv::Mat a = cv::imread(image0_.str()), b = cv::imread(image1_.str());
  const MatchOutput pixels = matcher.match_images(ImageView{a.data, a.cols, a.rows, 3},
                                                  ImageView{b.data, b.cols, b.rows, 3}, K(), K());
  ASSERT_EQ(pixels.matches.size(), files.matches.size());
  for (std::size_t i = 0; i < files.matches.size(); ++i)
    EXPECT_EQ(pixels.matches[i].logit, files.matches[i].logit) << i;
  EXPECT_EQ(pixels.E, files.E);
  expect_error(
      [&] {
        matcher.match_images(ImageView{}, ImageView{b.data, b.cols, b.rows});
      },
      "image0: an empty image");
  expect_error(
      [&] {
        matcher.match_images(ImageView{a.data, a.cols, a.rows, 2},
                             ImageView{b.data, b.cols, b.rows}, K(), K());
      },
      "image0: 2 channels");
}

// Two pairs of one N share a forward, a third of another N runs in its own: each result is that
// of filter on the pair alone.
TEST_F(MatcherFilter, BatchedFilterGivesThePerPairResults) {
  options_.ransac = true;
  Matcher matcher(options_);
  const FilterInput whole = rows_of(matcher.match_images(image0_.str(), image1_.str(), K(), K()));
  ASSERT_GE(whole.xy.size() / 4, 40u);
  FilterInput first = whole, second = whole, shorter = whole;
  first.xy.resize(4 * 30);
  second.xy.assign(whole.xy.begin() + 4 * 5, whole.xy.begin() + 4 * 35);
  shorter.xy.resize(4 * 20);
  shorter.K0 = shorter.K1 = std::nullopt;  // a pair without intrinsics needs fundamental mode
  expect_error(
      [&] {
        matcher.filter(std::vector<FilterInput>{first, shorter});
      },
      "filter pair 1: no intrinsics");
  shorter.K0 = shorter.K1 = K();
  const std::vector<FilterOutput> batch = matcher.filter({first, shorter, second});
  ASSERT_EQ(batch.size(), 3u);
  const FilterInput* inputs[] = {&first, &shorter, &second};
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const FilterOutput alone = matcher.filter(*inputs[i]);
    ASSERT_EQ(batch[i].logits.size(), inputs[i]->xy.size() / 4);
    expect_same_outputs(batch[i], alone);
    EXPECT_EQ(batch[i].ransac_inlier, alone.ransac_inlier);
    EXPECT_EQ(batch[i].ransac_inlier.size(), batch[i].logits.size());
  }
  EXPECT_NE(batch[0].logits, batch[2].logits);  // the batch kept the pairs apart
}

// A model with both side channels takes them per row, in side_channels()'s order; one trained to
// filter by ratio (use_ratio 1) scores every row in filter.
TEST_F(MatcherFilter, SideChannelsAreTakenPerRowInOrder) {
  write_tiny_checkpoint(checkpoint_.str(), 2, 2, 2);
  Matcher matcher(options_);
  EXPECT_EQ(matcher.side_channels(), (std::vector<std::string>{"ratio", "mutual"}));
  const MatchOutput a = matcher.match_images(image0_.str(), image1_.str(), K(), K());
  FilterInput in = rows_of(a);
  const std::size_t n = in.xy.size() / 4;
  expect_error([&] { matcher.filter(in); }, "0 side-channel values for " + std::to_string(n));
  Correspondences c;
  for (std::size_t i = 0; i < n; ++i) {
    const float ratio = 0.3f + 0.6f * static_cast<float>(i % 7) / 7, mutual = (i % 3) ? 1.f : 0.f;
    in.side.insert(in.side.end(), {ratio, mutual});
    c.points0.push_back({in.xy[4 * i], in.xy[4 * i + 1]});
    c.points1.push_back({in.xy[4 * i + 2], in.xy[4 * i + 3]});
    c.ratio.push_back(ratio);
    c.mutual.push_back(mutual);
  }
  const FilterOutput f = matcher.filter(in);
  const MatchOutput m = matcher.match_correspondences(c, K(), K());
  ASSERT_EQ(m.matches.size(), n);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(f.logits[i], m.matches[i].logit) << i;
  std::swap(in.side[0], in.side[1]);  // ratio and mutual of row 0 swapped: another score
  EXPECT_NE(matcher.filter(in).logits[0], f.logits[0]);
  in.side[3] = NAN;
  expect_error([&] { matcher.filter(in); }, "side channel 1 of correspondence 1 is nan");

  write_tiny_checkpoint(checkpoint_.str(), 0, 1, 0);
  Matcher ratio_filter(options_);
  EXPECT_TRUE(ratio_filter.side_channels().empty());
  FilterInput plain = rows_of(a);
  EXPECT_EQ(ratio_filter.filter(plain).logits.size(), n);
}

TEST_F(MatcherFilter, BadRowsAreMatcherErrorsNamingThem) {
  Matcher matcher(options_);
  FilterInput in;
  in.K0 = in.K1 = K();
  in.xy.assign(4 * 7, 1.f);
  expect_error([&] { matcher.filter(in); }, "filter: 7 correspondences, at least 8");
  in.xy.assign(4 * 10 + 2, 1.f);
  expect_error([&] { matcher.filter(in); }, "42 correspondence values, not N x 4");
  in.xy.assign(4 * 10, 1.f);
  in.xy[9] = INFINITY;
  expect_error([&] { matcher.filter(in); }, "not finite");
  in.xy[9] = 1;
  in.K1 = std::nullopt;
  expect_error([&] { matcher.filter(in); }, "both images or of neither");
  expect_error([&] { matcher.filter(std::vector<FilterInput>{}); }, "no pairs");
}

}  // namespace
}  // namespace oanet::test
