// --draw with many kept matches (host/match/match_drawing.h): at most --draw-max lines, spread
// over the image rather than the most confident ones alone, and a count of those left out.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "host/match/match_drawing.h"
#include "tests/support/temp_path.h"

namespace oanet::test {
namespace {

constexpr int kW = 400, kH = 300;

// |clustered| confident matches in a 40-pixel corner of image 0, |spread| weak ones all over it,
// and as many rejected ones; every match joins a point to itself in image 1.
MatchResult crowded_result(int clustered, int spread) {
  MatchResult r;
  cv::RNG rng(11);
  auto add = [&](float x, float y, double weight, bool inlier) {
    const int i = static_cast<int>(r.putative.keypoints0.size());
    r.putative.keypoints0.emplace_back(x, y);
    r.putative.keypoints1.emplace_back(x, y);
    r.putative.index0.push_back(i);
    r.putative.index1.push_back(i);
    r.used.push_back(i);
    r.weights.push_back(weight);
    r.logits.push_back(inlier ? std::atanh(std::max(weight, 1e-3)) : -1);
    r.inlier.push_back(inlier);
  };
  for (int i = 0; i < clustered; ++i)
    add(rng.uniform(0.f, 40.f), rng.uniform(0.f, 40.f), rng.uniform(0.9, 0.99), true);
  for (int i = 0; i < spread; ++i)
    add(rng.uniform(0.f, float(kW)), rng.uniform(0.f, float(kH)), rng.uniform(0.1, 0.2), true);
  for (int i = 0; i < clustered + spread; ++i)
    add(rng.uniform(0.f, float(kW)), rng.uniform(0.f, float(kH)), 0, false);
  return r;
}

TEST(MatchDrawing, ManyKeptMatchesAreThinnedOutOverTheImage) {
  const MatchResult r = crowded_result(1000, 100);
  const std::vector<std::size_t> drawn = lines_to_draw(r, cv::Size(kW, kH), 60);
  ASSERT_EQ(drawn.size(), 60u);
  EXPECT_EQ(std::set<std::size_t>(drawn.begin(), drawn.end()).size(), drawn.size());
  int outside_corner = 0;
  for (const std::size_t k : drawn) {
    ASSERT_TRUE(r.inlier[k]) << "a rejected match was drawn";
    const cv::Point2f p = r.putative.keypoints0[static_cast<std::size_t>(r.used[k])];
    outside_corner += p.x >= 40 || p.y >= 40;
  }
  // The 60 most confident are all in the corner; spread over a grid of ~60 cells, the corner's
  // cell or two hold a few and the rest come from everywhere else.
  EXPECT_GE(outside_corner, 45) << "the lines are not spread over the image";
  // Few kept matches: every one of them.
  EXPECT_EQ(lines_to_draw(crowded_result(10, 5), cv::Size(kW, kH), 60).size(), 15u);
}

TEST(MatchDrawing, ThePictureSaysHowManyWereLeftOut) {
  TempPath png(".png");
  const MatchResult r = crowded_result(500, 100);
  const cv::Mat image(kH, kW, CV_8UC3, cv::Scalar(90, 90, 90));
  DrawOptions options;
  options.max_lines = 50;
  const DrawingSummary summary = write_match_drawing(image, image, r, options, png.str());
  EXPECT_EQ(summary.kept, 600u);
  EXPECT_EQ(summary.drawn, 50u);
  EXPECT_EQ(summary.left_out(), 550u);
  const cv::Mat picture = cv::imread(png.str());
  ASSERT_FALSE(picture.empty());
  // The legend: black text on a light box at the top left.
  cv::Mat legend;
  cv::cvtColor(picture(cv::Rect(0, 0, 200, 20)), legend, cv::COLOR_BGR2GRAY);
  double lowest = 255, highest = 0;
  cv::minMaxLoc(legend, &lowest, &highest);
  EXPECT_LT(lowest, 60);
  EXPECT_GT(highest, 200);
}

}  // namespace
}  // namespace oanet::test
