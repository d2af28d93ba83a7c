// The per-image features of a collection run (host/match/feature_cache.h): one extraction per
// image however many pairs and threads ask, a new one when the file changes or the record was
// dropped to stay within the bound, and a failure kept like a result.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "host/match/feature_cache.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"

namespace oanet::test {
namespace {

class FeatureCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_.str());
    for (int i = 0; i < 3; ++i)
      ASSERT_TRUE(cv::imwrite(path(i), random_texture(200, 150, static_cast<std::uint64_t>(i))));
    sift_.features = 200;
  }
  std::string path(int i) const { return dir_.str() + "/" + std::to_string(i) + ".png"; }
  TempPath dir_{""};
  SiftOptions sift_;
};

TEST_F(FeatureCacheTest, EachImageIsExtractedOnceForEveryCallerAndThread) {
  FeatureCache cache(std::size_t{64} << 20, sift_);
  std::vector<std::thread> threads;
  std::vector<std::shared_ptr<const ImageRecord>> got(8);
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] { got[static_cast<std::size_t>(t)] = cache.get(path(t % 2)); });
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < 8; ++t) EXPECT_EQ(got[static_cast<std::size_t>(t)], got[t % 2 == 0 ? 0 : 1]);
  EXPECT_EQ(cache.get(path(0)), got[0]);
  const FeatureCache::Stats s = cache.stats();
  EXPECT_EQ(s.extractions.at(path(0)), 1);
  EXPECT_EQ(s.extractions.at(path(1)), 1);
  EXPECT_EQ(s.misses, 2);
  EXPECT_EQ(s.hits, 7);
  EXPECT_EQ(got[0]->size, cv::Size(200, 150));
  EXPECT_EQ(got[0]->features.points.size(), static_cast<std::size_t>(got[0]->features.descriptors.rows));
  EXPECT_EQ(got[0]->exif.source, KSource::kNone);  // a PNG: no EXIF
}

TEST_F(FeatureCacheTest, ARewrittenFileIsExtractedAgain) {
  FeatureCache cache(std::size_t{64} << 20, sift_);
  const auto first = cache.get(path(0));
  ASSERT_TRUE(cv::imwrite(path(0), random_texture(220, 150, 9)));  // another size and content
  std::filesystem::last_write_time(path(0), std::filesystem::last_write_time(path(0)) +
                                                std::chrono::seconds(5));
  const auto second = cache.get(path(0));
  EXPECT_EQ(second->size, cv::Size(220, 150));
  EXPECT_EQ(cache.stats().extractions.at(path(0)), 2);
  EXPECT_EQ(first->size, cv::Size(200, 150));  // a caller's record stays valid
}

TEST_F(FeatureCacheTest, TheBoundDropsTheLeastRecentlyUsed) {
  const std::size_t one = FeatureCache(std::size_t{64} << 20, sift_).get(path(0))->bytes();
  FeatureCache cache(one * 2 + one / 2, sift_);  // room for two records
  cache.get(path(0));
  cache.get(path(1));
  cache.get(path(0));  // 1 is now the least recently used
  cache.get(path(2));  // drops 1
  cache.get(path(0));
  cache.get(path(1));  // extracted again
  const FeatureCache::Stats s = cache.stats();
  EXPECT_EQ(s.extractions.at(path(0)), 1);
  EXPECT_EQ(s.extractions.at(path(1)), 2);
  EXPECT_GE(s.dropped, 1);
  EXPECT_LE(s.peak_bytes, one * 2 + one / 2 + one);  // never more than the bound plus one record
}

TEST_F(FeatureCacheTest, AFailedExtractionIsKeptAndRethrown) {
  const std::string blank = dir_.str() + "/blank.png";
  ASSERT_TRUE(cv::imwrite(blank, cv::Mat(100, 100, CV_8UC3, cv::Scalar(128, 128, 128))));
  FeatureCache cache(std::size_t{64} << 20, sift_);
  EXPECT_THROW(cache.get(blank), TooFewMatches);
  EXPECT_THROW(cache.get(blank), TooFewMatches);
  EXPECT_EQ(cache.stats().extractions.at(blank), 1);
  EXPECT_THROW(cache.get(dir_.str() + "/missing.png"), Error);
}

}  // namespace
}  // namespace oanet::test
