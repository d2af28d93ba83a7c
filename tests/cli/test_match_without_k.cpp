// `oanet match a b` with no flags: K from EXIF, else a fundamental-mode model shipped next to the
// default one, else COLMAP's prior with the default model; --json and the summary say which
// source gave K and which model ran in which mode. The default model is a tiny checkpoint in a
// folder $OANET_MODEL points into; the photos are the synthetic views, as PNG (no EXIF) or as
// JPEG with EXIF written by libexif (tests/support/exif_jpeg.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "host/match/intrinsics_sources.h"
#include "tests/support/cli_run.h"
#include "tests/support/exif_jpeg.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 240, kHeight = 180;

class MatchWithoutK : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(path("models"));
    views_ = synthetic_views(kWidth, kHeight);
    ASSERT_TRUE(cv::imwrite(path("a.png"), views_.image0));
    ASSERT_TRUE(cv::imwrite(path("b.png"), views_.image1));
    write_tiny_checkpoint(path("models/default.h5"));
  }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  // oanet match IMG0 IMG1 with the default model in models/ and nothing else that chooses.
  CliResult match(const std::string& a, const std::string& b) const {
    return run_cli_with_env("OANET_MODEL=" + path("models/default.h5"),
                            "match " + path(a) + " " + path(b) +
                                " --features 300 --device cpu --json " + path("m.json"));
  }
  nlohmann::json report() const {
    std::ifstream in(path("m.json"));
    return nlohmann::json::parse(in);
  }

  TempPath dir_{""};
  SyntheticViews views_;
};

void expect_K(const nlohmann::json& image, const Intrinsics& K) {
  ASSERT_TRUE(image.contains("K")) << image.dump();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(image["K"][i].get<double>(), K[i], 1e-9) << i;
}

TEST_F(MatchWithoutK, PhotosWithoutExifTakeThePriorWithTheEssentialModel) {
  const CliResult r = match("a.png", "b.png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("K: image 0: prior (f = 1.2 max(w, h)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("essential mode, the default model; no fundamental-mode model"),
            std::string::npos)
      << r.output;
  const nlohmann::json j = report();
  EXPECT_EQ(j["mode"], "essential");
  EXPECT_TRUE(j["calibrated"].get<bool>());
  EXPECT_EQ(j["checkpoint"], path("models/default.h5"));
  for (const auto& image : j["images"]) {
    EXPECT_EQ(image["K_source"], "prior");
    expect_K(image, prior_intrinsics(cv::Size(kWidth, kHeight)));
  }
  EXPECT_TRUE(j.contains("E"));
  EXPECT_TRUE(j["pose"]["ok"].get<bool>());
}

TEST_F(MatchWithoutK, AFundamentalModelNextToTheDefaultRunsWhenAnImageHasNoK) {
  write_tiny_checkpoint(path("models/fundamental.h5"), 0, -1, -1, true);
  CliResult r = match("a.png", "b.png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("fundamental mode, the fundamental-mode model shipped next to the "
                          "default one"),
            std::string::npos)
      << r.output;
  nlohmann::json j = report();
  EXPECT_EQ(j["mode"], "fundamental");
  EXPECT_EQ(j["checkpoint"], path("models/fundamental.h5"));
  EXPECT_FALSE(j["calibrated"].get<bool>());
  EXPECT_EQ(j["images"][0]["K_source"], "none");
  EXPECT_FALSE(j["images"][0].contains("K"));
  EXPECT_EQ(j["F"].size(), 9u);

  // Both photos with an EXIF focal: K is known, so the default (essential) model runs.
  ExifTags tags;
  tags.focal35 = 35;
  write_jpeg_with_exif(path("a.jpg"), views_.image0, tags);
  write_jpeg_with_exif(path("b.jpg"), views_.image1, tags);
  r = match("a.jpg", "b.jpg");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("K: image 0: EXIF (FocalLengthIn35mmFilm 35 mm)"), std::string::npos)
      << r.output;
  j = report();
  EXPECT_EQ(j["mode"], "essential");
  EXPECT_EQ(j["checkpoint"], path("models/default.h5"));
  const double f = 35.0 / 36 * kWidth;
  for (const auto& image : j["images"]) {
    EXPECT_EQ(image["K_source"], "exif");
    expect_K(image, make_intrinsics(f, f, (kWidth - 1) / 2.0, (kHeight - 1) / 2.0, "test"));
  }
  // One photo with EXIF and one without: the fundamental model, without K.
  r = match("a.jpg", "b.png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(report()["mode"], "fundamental");
}

TEST_F(MatchWithoutK, BadExifWarnsAndFallsBackToThePrior) {
  ExifTags nan;
  nan.focal = Rational{0, 0};
  nan.x_resolution = Rational{2540, 1};
  write_jpeg_with_exif(path("a.jpg"), views_.image0, nan);
  write_bytes(path("b.jpg"),
              jpeg_with_app1(views_.image1, exif_block(nan).substr(0, 30)));  // truncated
  const CliResult r = match("a.jpg", "b.jpg");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: " + path("a.jpg") + ": EXIF FocalLength is nan; K from the "
                          "prior"),
            std::string::npos)
      << r.output;
  const nlohmann::json j = report();
  EXPECT_EQ(j["images"][0]["K_source"], "prior");
  EXPECT_EQ(j["images"][1]["K_source"], "prior");
  expect_K(j["images"][0], prior_intrinsics(cv::Size(kWidth, kHeight)));
}

}  // namespace
}  // namespace oanet::test
