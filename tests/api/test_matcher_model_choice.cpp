// oanet::Matcher without MatcherOptions::checkpoint chooses the model of each pair as `oanet match`
// does (host/match/default_model.h): a pair without both K (PNGs carry no EXIF) runs on the
// fundamental-mode model shipped beside the default, loaded on the first such pair, every other
// pair on the default; a given checkpoint runs every pair. $OANET_MODEL names the default, as
// tests/cli/test_match_shipped_models.cpp does for the command.
#include <gtest/gtest.h>
#include <oanet/matcher.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "tests/support/shipped_models.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

class MatcherModelChoice : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.str());
    views_ = synthetic_views(320, 240);
    ASSERT_TRUE(cv::imwrite(path("a.png"), views_.image0));
    ASSERT_TRUE(cv::imwrite(path("b.png"), views_.image1));
    if (const char* old = std::getenv("OANET_MODEL")) old_model_ = old;
    options_.device = "cpu";
    options_.features = 500;
  }
  void TearDown() override {
    if (old_model_)
      setenv("OANET_MODEL", old_model_->c_str(), 1);
    else
      unsetenv("OANET_MODEL");
  }
  static void use_default_model(const std::string& model) {
    ASSERT_EQ(setenv("OANET_MODEL", model.c_str(), 1), 0);
  }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  CameraIntrinsics K() const { return {views_.fx, views_.fy, views_.cx, views_.cy}; }
  MatchOutput match(Matcher& m, bool with_k) const {
    if (with_k) return m.match_images(path("a.png"), path("b.png"), K(), K());
    return m.match_images(path("a.png"), path("b.png"));
  }

  TempPath dir_{""};
  SyntheticViews views_;
  MatcherOptions options_;
  std::optional<std::string> old_model_;
};

bool some_nonzero(const std::array<double, 9>& m) {
  for (double v : m)
    if (v != 0) return true;
  return false;
}

TEST_F(MatcherModelChoice, ShippedModelsWithoutKTheFundamentalOneWithKTheDefault) {
  use_default_model(default_model_path());
  Matcher matcher(options_);
  EXPECT_EQ(matcher.checkpoint(), default_model_path());
  const MatchOutput without = match(matcher, false);
  EXPECT_EQ(fs::path(without.checkpoint).filename(), "oanet_v2_fundamental.h5");
  EXPECT_EQ(fs::path(without.checkpoint).parent_path(),
            fs::path(default_model_path()).parent_path());
  EXPECT_EQ(without.k_source0, "none");
  EXPECT_EQ(without.k_source1, "none");
  EXPECT_FALSE(without.calibrated);
  EXPECT_TRUE(some_nonzero(without.F));
  EXPECT_FALSE(some_nonzero(without.E));
  EXPECT_GE(without.matches.size(), 8u);

  const MatchOutput with = match(matcher, true);
  EXPECT_EQ(with.checkpoint, default_model_path());
  EXPECT_EQ(with.k_source0, "given");
  EXPECT_EQ(with.k_source1, "given");
  EXPECT_TRUE(with.calibrated);
  EXPECT_TRUE(some_nonzero(with.E));
  EXPECT_EQ(matcher.checkpoint(), default_model_path());  // filter's model stays the default
}

TEST_F(MatcherModelChoice, InMemoryImagesWithoutKRunTheFundamentalModel) {
  use_default_model(default_model_path());
  Matcher matcher(options_);
  const cv::Mat a = cv::imread(path("a.png")), b = cv::imread(path("b.png"));
  const ImageView v0{a.data, a.cols, a.rows, 3}, v1{b.data, b.cols, b.rows, 3};
  const MatchOutput out = matcher.match_images(v0, v1);
  EXPECT_EQ(fs::path(out.checkpoint).filename(), "oanet_v2_fundamental.h5");
  EXPECT_EQ(out.k_source0, "none");
  EXPECT_FALSE(out.calibrated);
}

// Tiny models in a folder of their own: the fundamental one is read on the first pair without K,
// not before (removed after the constructor, a pair with K still runs; one without fails on it).
TEST_F(MatcherModelChoice, TheFundamentalModelIsLoadedOnFirstNeed) {
  fs::create_directories(path("models"));
  write_tiny_checkpoint(path("models/essential.h5"));
  write_tiny_checkpoint(path("models/fundamental.h5"), 0, -1, -1, true);
  use_default_model(path("models/essential.h5"));
  Matcher matcher(options_);
  fs::remove(path("models/fundamental.h5"));
  EXPECT_EQ(match(matcher, true).checkpoint, path("models/essential.h5"));
  try {
    match(matcher, false);
    ADD_FAILURE() << "expected MatcherError";
  } catch (const MatcherError& e) {
    EXPECT_NE(std::string(e.what()).find("fundamental.h5"), std::string::npos) << e.what();
  }
}

TEST_F(MatcherModelChoice, TinyModelsChooseForImagesAndCorrespondences) {
  fs::create_directories(path("models"));
  write_tiny_checkpoint(path("models/essential.h5"));
  write_tiny_checkpoint(path("models/fundamental.h5"), 0, -1, -1, true);
  use_default_model(path("models/essential.h5"));
  Matcher matcher(options_);
  const MatchOutput without = match(matcher, false);
  EXPECT_EQ(without.checkpoint, path("models/fundamental.h5"));
  EXPECT_EQ(without.k_source0, "none");
  EXPECT_EQ(without.k_source1, "none");
  // One K given is not both: the fundamental model, F alone (the one K is not used).
  const MatchOutput one = matcher.match_images(path("a.png"), path("b.png"), K());
  EXPECT_EQ(one.checkpoint, path("models/fundamental.h5"));
  EXPECT_EQ(one.k_source0, "none");
  EXPECT_EQ(one.k_source1, "none");
  EXPECT_FALSE(one.calibrated);
  Correspondences c;
  for (const Match& m : without.matches) {
    c.points0.push_back(without.keypoints0[static_cast<std::size_t>(m.index0)]);
    c.points1.push_back(without.keypoints1[static_cast<std::size_t>(m.index1)]);
  }
  const MatchOutput again = matcher.match_correspondences(c);
  EXPECT_EQ(again.checkpoint, path("models/fundamental.h5"));
  EXPECT_FALSE(again.calibrated);
  EXPECT_EQ(matcher.match_correspondences(c, K(), K()).checkpoint, path("models/essential.h5"));
}

TEST_F(MatcherModelChoice, AGivenCheckpointRunsEveryPair) {
  fs::create_directories(path("models"));
  write_tiny_checkpoint(path("models/essential.h5"));
  write_tiny_checkpoint(path("models/fundamental.h5"), 0, -1, -1, true);
  options_.checkpoint = path("models/essential.h5");
  Matcher matcher(options_);
  const MatchOutput out = match(matcher, false);
  EXPECT_EQ(out.checkpoint, path("models/essential.h5"));
  EXPECT_EQ(out.k_source0, "prior");
  EXPECT_EQ(out.k_source1, "prior");
  EXPECT_TRUE(out.calibrated);
}

}  // namespace
}  // namespace oanet::test
