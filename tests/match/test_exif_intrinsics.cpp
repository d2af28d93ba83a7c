// K from a photo's EXIF (host/match/exif_intrinsics.h) and the prior (intrinsics_sources.h), on
// JPEGs whose EXIF libexif writes in the test (tests/support/exif_jpeg.h): the 35 mm focal, the
// focal with the sensor size (and a resized copy), the orientation OpenCV applies, and bad EXIF
// of every kind, which gives no K and a warning, never a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "host/match/exif_intrinsics.h"
#include "host/match/intrinsics_sources.h"
#include "tests/support/exif_jpeg.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"

namespace oanet::test {
namespace {

constexpr int kW = 320, kH = 240;

class ExifIntrinsicsTest : public ::testing::Test {
 protected:
  void SetUp() override { std::filesystem::create_directories(dir_.str()); }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  // A photo with |tags|, decoded as oanet match decodes it.
  ExifIntrinsics read(const ExifTags& tags, cv::Size* decoded = nullptr) {
    const std::string p = path(std::to_string(count_++) + ".jpg");
    write_jpeg_with_exif(p, image_, tags);
    return read_file(p, decoded);
  }
  static ExifIntrinsics read_file(const std::string& path, cv::Size* decoded = nullptr) {
    const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    EXPECT_FALSE(image.empty()) << path;
    if (decoded) *decoded = image.size();
    return intrinsics_from_exif(path, image.size());
  }

  TempPath dir_{""};
  cv::Mat image_ = random_texture(kW, kH, 7);
  int count_ = 0;
};

void expect_K(const ExifIntrinsics& e, double fx, double fy, double cx, double cy) {
  ASSERT_TRUE(e.K.has_value()) << e.warning;
  EXPECT_NEAR((*e.K)[0], fx, 1e-9);
  EXPECT_NEAR((*e.K)[4], fy, 1e-9);
  EXPECT_NEAR((*e.K)[2], cx, 1e-12);
  EXPECT_NEAR((*e.K)[5], cy, 1e-12);
  EXPECT_TRUE(e.warning.empty()) << e.warning;
}

// A 6.4 × 4.8 mm sensor of 640 × 480 pixels, with pixels 20 % taller than wide so that fx ≠ fy:
// 2540 and 3048 pixels per inch; a 4.8 mm lens.
ExifTags sensor_tags() {
  ExifTags t;
  t.focal = Rational{48, 10};
  t.x_resolution = Rational{2540, 1};
  t.y_resolution = Rational{3048, 1};
  t.resolution_unit = 2;
  return t;
}

TEST_F(ExifIntrinsicsTest, FocalLengthIn35mmFilmScalesTheLongerSide) {
  ExifTags t;
  t.focal35 = 28;
  t.focal = Rational{5, 1};  // ignored: the 35 mm focal comes first
  const ExifIntrinsics e = read(t);
  expect_K(e, 28.0 / 36 * kW, 28.0 / 36 * kW, (kW - 1) / 2.0, (kH - 1) / 2.0);
  EXPECT_NE(e.detail.find("FocalLengthIn35mmFilm 28"), std::string::npos) << e.detail;
}

TEST_F(ExifIntrinsicsTest, FocalLengthWithTheSensorResolution) {
  // f = 4.8 mm · 2540 / 25.4 = 480 px, 4.8 · 3048 / 25.4 = 576 px.
  expect_K(read(sensor_tags()), 480, 576, (kW - 1) / 2.0, (kH - 1) / 2.0);
  // The camera wrote 640 × 480; this copy has half of that: half the focal in pixels.
  ExifTags resized = sensor_tags();
  resized.pixel_x = 2 * kW;
  resized.pixel_y = 2 * kH;
  expect_K(read(resized), 240, 288, (kW - 1) / 2.0, (kH - 1) / 2.0);
  // Centimetres: 1000 px/cm is 2540 px/inch.
  ExifTags cm = sensor_tags();
  cm.x_resolution = cm.y_resolution = Rational{1000, 1};
  cm.resolution_unit = 3;
  expect_K(read(cm), 480, 480, (kW - 1) / 2.0, (kH - 1) / 2.0);
}

TEST_F(ExifIntrinsicsTest, OrientationSixGivesTheKOfTheRotatedPixels) {
  ExifTags t = sensor_tags();
  t.orientation = 6;  // stored 320 × 240, shown rotated 90° clockwise
  cv::Size decoded;
  const ExifIntrinsics e = read(t, &decoded);
  ASSERT_EQ(decoded, cv::Size(kH, kW)) << "OpenCV did not apply the EXIF orientation";
  EXPECT_EQ(e.orientation, 6);
  // The stored x axis is the decoded y axis: fx and fy swap, the centre is the decoded one.
  expect_K(e, 576, 480, (kH - 1) / 2.0, (kW - 1) / 2.0);
  // The 35 mm focal scales the longer side, whichever way up.
  ExifTags f35;
  f35.focal35 = 50;
  f35.orientation = 6;
  expect_K(read(f35), 50.0 / 36 * kW, 50.0 / 36 * kW, (kH - 1) / 2.0, (kW - 1) / 2.0);
}

TEST_F(ExifIntrinsicsTest, NoExifIsNoKAndNoWarning) {
  const std::string png = path("plain.png");
  ASSERT_TRUE(cv::imwrite(png, image_));
  ExifIntrinsics e = read_file(png);
  EXPECT_FALSE(e.K.has_value());
  EXPECT_TRUE(e.warning.empty()) << e.warning;
  // A focal in mm without the sensor size says nothing about pixels: no K, nothing wrong.
  ExifTags lens_only;
  lens_only.focal = Rational{48, 10};
  e = read(lens_only);
  EXPECT_FALSE(e.K.has_value());
  EXPECT_TRUE(e.warning.empty()) << e.warning;
}

TEST_F(ExifIntrinsicsTest, BadFocalsGiveAWarningAndNoK) {
  struct Case {
    const char* what;
    ExifTags tags;
    const char* says;
  };
  ExifTags zero35, absurd35, zero, nan, infinite, absurd, bad_sensor, bad_unit;
  zero35.focal35 = 0;
  absurd35.focal35 = 9000;
  zero = sensor_tags(), zero.focal = Rational{0, 1};
  nan = sensor_tags(), nan.focal = Rational{0, 0};
  infinite = sensor_tags(), infinite.focal = Rational{5, 0};
  absurd = sensor_tags(), absurd.x_resolution = Rational{1, 1000};  // 0.002 px per inch
  bad_sensor = sensor_tags(), bad_sensor.x_resolution = Rational{0, 0};
  bad_unit = sensor_tags(), bad_unit.resolution_unit = 9;
  for (const Case& c : {Case{"35 mm focal 0", zero35, "FocalLengthIn35mmFilm is 0"},
                        Case{"35 mm focal 9000", absurd35, "FocalLengthIn35mmFilm 9000"},
                        Case{"focal 0", zero, "FocalLength is 0"},
                        Case{"focal 0/0", nan, "FocalLength is nan"},
                        Case{"focal 5/0", infinite, "FocalLength is inf"},
                        Case{"absurd sensor", absurd, "35 mm-equivalent outside"},
                        Case{"sensor 0/0", bad_sensor, "sensor size"},
                        Case{"unit 9", bad_unit, "sensor size"}}) {
    const ExifIntrinsics e = read(c.tags);
    EXPECT_FALSE(e.K.has_value()) << c.what;
    EXPECT_NE(e.warning.find(c.says), std::string::npos) << c.what << ": " << e.warning;
  }
}

// Every truncation of a valid EXIF block, and blocks of noise, in an otherwise valid JPEG: no
// crash; either no K (corrupt or missing tags, with a warning when libexif saw corruption) or
// exactly the K of the tags that survived.
TEST_F(ExifIntrinsicsTest, TruncatedOrGarbledExifNeverCrashes) {
  ExifTags t;
  t.focal35 = 28;
  t.orientation = 1;
  const std::string block = exif_block(t);
  int warned = 0;
  for (std::size_t n = 0; n < block.size(); ++n) {
    write_bytes(path("cut.jpg"), jpeg_with_app1(image_, block.substr(0, n)));
    const ExifIntrinsics e = read_file(path("cut.jpg"));
    if (e.K) {
      EXPECT_NEAR((*e.K)[0], 28.0 / 36 * kW, 1e-9) << n << " bytes";
    }
    warned += !e.warning.empty();
  }
  EXPECT_GT(warned, 0) << "no truncation was reported as corrupt";
  cv::RNG rng(3);
  for (int i = 0; i < 200; ++i) {
    std::string noise = "Exif";
    noise += std::string(2, '\0');
    noise += i % 2 ? "II*\0" : "MM\0*";
    for (int k = rng.uniform(0, 300); k > 0; --k) noise += static_cast<char>(rng.uniform(0, 256));
    write_bytes(path("noise.jpg"), jpeg_with_app1(image_, noise));
    const ExifIntrinsics e = read_file(path("noise.jpg"));
    if (e.K) {
      EXPECT_GT((*e.K)[0], 0);
      EXPECT_TRUE(std::isfinite((*e.K)[0]));
    }
  }
}

TEST(IntrinsicsSources, PriorIsColmapsAtTheCentre) {
  const Intrinsics K = prior_intrinsics(cv::Size(1080, 695));
  EXPECT_DOUBLE_EQ(K[0], 1.2 * 1080);
  EXPECT_DOUBLE_EQ(K[4], 1.2 * 1080);
  EXPECT_DOUBLE_EQ(K[2], 539.5);
  EXPECT_DOUBLE_EQ(K[5], 347);
  EXPECT_DOUBLE_EQ(prior_intrinsics(cv::Size(695, 1080))[0], 1.2 * 1080);
}

TEST(IntrinsicsSources, CompletingAPairDependsOnTheModel) {
  const cv::Size size(400, 300);
  const Intrinsics given = make_intrinsics(500, 500, 200, 150, "test");
  ImageIntrinsics known{given, KSource::kExif, "", ""}, unknown;
  ImageIntrinsics a = known, b = unknown;
  // Essential mode: the prior where K is missing.
  std::optional<CameraPair> c = complete_cameras(a, size, b, size, false);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->K0, given);
  EXPECT_EQ(c->K1, prior_intrinsics(size));
  EXPECT_EQ(a.source, KSource::kExif);
  EXPECT_EQ(b.source, KSource::kPrior);
  // Fundamental mode: no K at all unless both are known.
  a = known, b = unknown;
  EXPECT_FALSE(complete_cameras(a, size, b, size, true).has_value());
  EXPECT_EQ(a.source, KSource::kNone);
  EXPECT_EQ(b.source, KSource::kNone);
  a = known, b = known;
  c = complete_cameras(a, size, b, size, true);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->K1, given);
  EXPECT_STREQ(k_source_name(KSource::kExif), "exif");
  EXPECT_STREQ(k_source_name(KSource::kPrior), "prior");
}

}  // namespace
}  // namespace oanet::test
