// `oanet match` inputs with ranges (issue #30): images checked before decoding (a truncated or
// corrupt PNG or JPEG, a header beyond --max-pixels, a FIFO or /dev/zero), intrinsics that fit the
// image, RANSAC settings in range, and degenerate geometry (identical images) reported as
// ok: false with the reason. Each once gave exit 0 with a confident pose, or an OpenCV message.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "tests/support/cli_run.h"
#include "tests/support/file_bytes.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

std::string big_endian(std::uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

// A PNG signature and IHDR chunk declaring |width| x |height| RGB, and no pixel data.
std::string png_header(std::uint32_t width, std::uint32_t height) {
  const std::string ihdr = "IHDR" + big_endian(width) + big_endian(height) +
                           std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB
  const auto crc = static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(ihdr.data()), static_cast<uInt>(ihdr.size())));
  return std::string("\x89PNG\r\n\x1a\n", 8) + big_endian(13) + ihdr + big_endian(crc);
}

class MatchInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.str());
    views_ = synthetic_views(240, 180);
    ASSERT_TRUE(cv::imwrite(path("a.png"), views_.image0));
    ASSERT_TRUE(cv::imwrite(path("b.png"), views_.image1));
    ASSERT_TRUE(cv::imwrite(path("a.jpg"), views_.image0));
    write_tiny_checkpoint(path("model.h5"));
  }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  std::string K(double fx, double cx) const {
    std::ostringstream s;
    s << fx << "," << fx << "," << cx << "," << views_.cy;
    return s.str();
  }
  std::string K() const { return K(views_.fx, views_.cx); }
  std::string match(const std::string& image0, const std::string& image1) const {
    return "match " + image0 + " " + image1 + " --checkpoint " + path("model.h5") +
           " --features 300 --device cpu";
  }
  std::string match_ab() const { return match(path("a.png"), path("b.png")) + " --K0 " + K(); }
  void expect_exit(const CliResult& r, int code, std::initializer_list<std::string> parts) const {
    EXPECT_EQ(r.exit_code, code) << r.output;
    for (const std::string& p : parts)
      EXPECT_NE(r.output.find(p), std::string::npos) << "lacks '" << p << "':\n" << r.output;
  }

  TempPath dir_{""};
  SyntheticViews views_;
};

TEST_F(MatchInputs, TruncatedImagesAreErrorsNamingThem) {
  const std::string jpg = file_bytes(path("a.jpg")), png = file_bytes(path("a.png"));
  write_bytes(path("cut.jpg"), jpg.substr(0, jpg.size() / 2));
  write_bytes(path("cut.png"), png.substr(0, png.size() / 2));
  expect_exit(run_cli(match(path("cut.jpg"), path("b.png")) + " --K0 " + K()), 3,
              {path("cut.jpg"), "corrupt or truncated", "libjpeg", "Premature end"});
  expect_exit(run_cli(match(path("a.png"), path("cut.png")) + " --K0 " + K()), 3,
              {path("cut.png"), "corrupt or truncated", "libpng"});
}

TEST_F(MatchInputs, AChangedByteOfAPngIsAnError) {
  std::string png = file_bytes(path("a.png"));
  png[png.find("IDAT") + 40] ^= 0x55;  // inside the compressed pixels: the chunk's CRC fails
  write_bytes(path("bad.png"), png);
  expect_exit(run_cli(match(path("bad.png"), path("b.png")) + " --K0 " + K()), 3,
              {path("bad.png"), "libpng"});
}

// A 100000² header with no pixels behind it: refused from the header, no allocation tried.
TEST_F(MatchInputs, AnImageBeyondMaxPixelsIsRefusedFromItsHeader) {
  write_bytes(path("huge.png"), png_header(100000, 100000));
  expect_exit(run_cli(match(path("huge.png"), path("b.png")) + " --K0 " + K()), 3,
              {path("huge.png"), "100000x100000", "more than --max-pixels 100000000"});
  expect_exit(run_cli(match_ab() + " --max-pixels 1000"), 3,
              {path("a.png"), "240x180 = 43200 pixels", "--max-pixels 1000"});
  EXPECT_EQ(run_cli(match_ab() + " --max-pixels 0").exit_code, 2);
}

TEST_F(MatchInputs, AFifoOrDeviceIsNotAnImage) {
  ASSERT_EQ(::mkfifo(path("fifo.png").c_str(), 0600), 0);
  expect_exit(run_cli(match(path("fifo.png"), path("b.png")) + " --K0 " + K()), 3,
              {path("fifo.png"), "not a regular file"});
  expect_exit(run_cli(match("/dev/zero", path("b.png")) + " --K0 " + K()), 3,
              {"/dev/zero", "not a regular file"});
}

TEST_F(MatchInputs, IntrinsicsOutsideTheImageAreErrors) {
  expect_exit(run_cli(match(path("a.png"), path("b.png")) + " --K0 " + K(1e38, views_.cx)), 3,
              {"K0", path("a.png"), "fx is 1e+38"});
  expect_exit(run_cli(match(path("a.png"), path("b.png")) + " --K0 " + K(views_.fx, 1e30)), 3,
              {"cx is 1e+30", "outside the image"});
  expect_exit(run_cli(match(path("a.png"), path("b.png")) + " --K0 " + K(views_.fx, -1e9)), 3,
              {"cx is -1e+09"});
  // A 9-value K with a negative fx, as a pairs line gives it.
  std::ostringstream line;
  line << "a.png b.png 0 0 " << -views_.fx << " 0 " << views_.cx << " 0 " << views_.fy << " "
       << views_.cy << " 0 0 1 " << views_.fx << " 0 " << views_.cx << " 0 " << views_.fy << " "
       << views_.cy << " 0 0 1\n";
  write_bytes(path("k.txt"), line.str());
  expect_exit(run_cli(match(path("a.png"), path("b.png")) + " --intrinsics " + path("k.txt")), 3,
              {"K0", "fx is -"});
  EXPECT_EQ(run_cli(match_ab()).exit_code, 0);
}

TEST_F(MatchInputs, RansacSettingsOutOfRangeAreUsageErrors) {
  for (const char* threshold : {"-1", "0", "inf", "nan"})
    expect_exit(run_cli(match_ab() + " --ransac --ransac-threshold " + threshold), 2,
                {"--ransac-threshold", "positive and finite"});
  for (const char* probability : {"2", "0", "1", "nan"})
    expect_exit(run_cli(match_ab() + " --ransac --ransac-prob " + probability), 2,
                {"--ransac-prob", "strictly between 0 and 1"});
  expect_exit(run_cli(match_ab() + " --ransac --ransac-iterations 2000000000"), 2,
              {"--ransac-iterations"});
}

// Identical images: every match stands still, so no relative pose exists.
TEST_F(MatchInputs, IdenticalImagesAreNoPose) {
  const CliResult r =
      run_cli(match(path("a.png"), path("a.png")) + " --K0 " + K() + " --json " + path("m.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pose: not recovered: no motion"), std::string::npos) << r.output;
  std::ifstream in(path("m.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["pose"]["ok"].get<bool>());
  EXPECT_NE(j["pose"]["reason"].get<std::string>().find("no motion"), std::string::npos);
}

TEST(MatchDevice, AnIndexPastAnyIntegerMatchesNoDevice) {
  const CliResult r = run_cli_with_env("OANET_DEVICE=99999999999999999999", "tune --points 64");
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_EQ(r.output.find("stoul"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace oanet::test
