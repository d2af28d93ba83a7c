// `oanet match`: one pair (JSON, picture, --max-size, --ransac), many pairs (--pairs: one JSON per
// pair, the summary, the eval table, a pair with too few matches skipped), and every bad input
// (exit code 3 naming the file, line and field). Images are made in the test
// (tests/support/synthetic_views.h), the model is a tiny untrained checkpoint, the CPU reference
// runs it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "tests/support/cli_run.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 240, kHeight = 180;

// A folder with images/a.png, images/b.png (the synthetic views), images/blank.png and a tiny
// checkpoint.
class MatchCli : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.str() + "/images");
    views_ = synthetic_views(kWidth, kHeight);
    ASSERT_TRUE(cv::imwrite(path("images/a.png"), views_.image0));
    ASSERT_TRUE(cv::imwrite(path("images/b.png"), views_.image1));
    ASSERT_TRUE(cv::imwrite(path("images/blank.png"),
                            cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128))));
    write_tiny_checkpoint(path("model.h5"));
  }

  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  std::string K() const {
    std::ostringstream s;
    s << views_.fx << "," << views_.fy << "," << views_.cx << "," << views_.cy;
    return s.str();
  }
  // A pairs-file line: names, rotations, K0, K1, and T_0to1 when |pose|.
  std::string pairs_line(const std::string& a, const std::string& b, bool pose) const {
    std::ostringstream s;
    s << a << " " << b << " 0 0";
    for (int i = 0; i < 2; ++i)
      s << " " << views_.fx << " 0 " << views_.cx << " 0 " << views_.fy << " " << views_.cy
        << " 0 0 1";
    if (pose)
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
          s << " " << (r == 3 ? (c == 3 ? 1.0 : 0.0) : c == 3 ? views_.t[r] : views_.R[r * 3 + c]);
    return s.str() + "\n";
  }
  std::string common() const {
    return " --checkpoint " + path("model.h5") + " --features 300 --device cpu";
  }
  std::string match_ab() const {
    return "match " + path("images/a.png") + " " + path("images/b.png") + common();
  }

  TempPath dir_{""};
  SyntheticViews views_;
};

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in);
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Width and height from a PNG's IHDR chunk, after checking the signature.
cv::Size png_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[24] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_EQ(std::memcmp(head, signature, 8), 0) << path << " is not a PNG";
  EXPECT_EQ(std::memcmp(head + 12, "IHDR", 4), 0);
  auto be32 = [&](int at) {
    return (head[at] << 24) | (head[at + 1] << 16) | (head[at + 2] << 8) | head[at + 3];
  };
  EXPECT_FALSE(cv::imread(path).empty()) << path << " does not decode";
  return {be32(16), be32(20)};
}

void expect_bad_input(const CliResult& r, std::initializer_list<std::string> parts) {
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const std::string& p : parts)
    EXPECT_NE(r.output.find(p), std::string::npos) << "output lacks '" << p << "':\n" << r.output;
}

TEST_F(MatchCli, OnePairWritesEveryMatchTheMatricesAndThePicture) {
  const CliResult r = run_cli(match_ab() + " --K0 " + K() + " --json " + path("m.json") +
                              " --draw " + path("m.png") + " --draw-rejected --draw-max 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("inliers (logit > 0)"), std::string::npos) << r.output;
  const nlohmann::json j = read_json(path("m.json"));
  EXPECT_EQ(j["mode"], "essential");
  EXPECT_EQ(j["images"][0]["width"], kWidth);
  const std::size_t n0 = j["keypoints0"].size(), n1 = j["keypoints1"].size();
  ASSERT_GE(n0, 8u);
  // use_ratio = use_mutual = 0: every keypoint of image 0 goes to the network.
  ASSERT_EQ(j["matches"].size(), n0);
  int inliers = 0;
  for (const auto& m : j["matches"]) {
    const double logit = m["logit"];
    EXPECT_NEAR(m["weight"].get<double>(), std::max(0.0, std::tanh(logit)), 1e-6);
    EXPECT_EQ(m["inlier"].get<bool>(), logit > 0);
    EXPECT_LT(m["index1"].get<std::size_t>(), n1);
    inliers += logit > 0;
  }
  EXPECT_EQ(j["inliers"], inliers);
  ASSERT_GT(inliers, 3);
  EXPECT_NE(r.output.find("--draw shows 3 of the " + std::to_string(inliers) + " kept matches"),
            std::string::npos)
      << r.output;
  // F = K⁻ᵀ E K⁻¹ up to scale and sign.
  const cv::Matx33d K(views_.fx, 0, views_.cx, 0, views_.fy, views_.cy, 0, 0, 1);
  cv::Matx33d E, F;
  for (int i = 0; i < 9; ++i) E.val[i] = j["E"][i], F.val[i] = j["F"][i];
  cv::Matx33d expected = K.inv().t() * E * K.inv();
  expected *= 1 / cv::norm(expected);
  if (expected.dot(F) < 0) expected *= -1;
  EXPECT_LT(cv::norm(expected - F), 1e-9);
  ASSERT_TRUE(j["pose"]["ok"].get<bool>());
  cv::Matx33d R;
  for (int i = 0; i < 9; ++i) R.val[i] = j["pose"]["R"][i];
  EXPECT_LT(cv::norm(R * R.t() - cv::Matx33d::eye()), 1e-9);
  for (const char* step : {"features", "matching", "network", "geometry"})
    EXPECT_GE(j["timings_ms"][step].get<double>(), 0) << step;
  EXPECT_EQ(png_size(path("m.png")), cv::Size(2 * kWidth + 8, kHeight));
}

TEST_F(MatchCli, MaxSizeRunsSiftSmallerButReportsOriginalPixels) {
  const cv::Mat big0 = random_texture(2 * kWidth, 2 * kHeight, 3);
  cv::Mat big1;
  cv::flip(big0, big1, 1);
  ASSERT_TRUE(cv::imwrite(path("big0.png"), big0));
  ASSERT_TRUE(cv::imwrite(path("big1.png"), big1));
  const CliResult r = run_cli("match " + path("big0.png") + " " + path("big1.png") + common() +
                              " --K0 " + K() + " --max-size " + std::to_string(kWidth) +
                              " --json " + path("m.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = read_json(path("m.json"));
  EXPECT_EQ(j["images"][0]["width"], 2 * kWidth);
  double largest_x = 0;
  for (const auto& p : j["keypoints0"]) {
    EXPECT_GE(p[0].get<double>(), -0.5);
    EXPECT_LT(p[0].get<double>(), 2 * kWidth - 0.5);
    largest_x = std::max(largest_x, p[0].get<double>());
  }
  EXPECT_GT(largest_x, kWidth);  // mapped back, not in the downscaled image's pixels
}

TEST_F(MatchCli, RansacReportsItsInliersAndOptions) {
  const CliResult r = run_cli(match_ab() + " --K0 " + K() + " --ransac --ransac-threshold 0.01 "
                              "--ransac-iterations 200 --json " + path("m.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = read_json(path("m.json"));
  EXPECT_TRUE(j["settings"]["ransac"].get<bool>());
  EXPECT_EQ(j["settings"]["ransac_options"]["iterations"], 200);
  EXPECT_TRUE(j["matches"][0].contains("ransac_inlier"));
}

TEST_F(MatchCli, ManyPairsWriteOneReportEachAndEvaluateThoseWithGroundTruth) {
  write_text(path("pairs.txt"), "# a comment\n" + pairs_line("a.png", "b.png", true) +
                                    pairs_line("b.png", "a.png", false) +
                                    pairs_line("a.png", "blank.png", true));
  const CliResult r = run_cli("match --pairs " + path("pairs.txt") + " --out " + path("out") +
                              common());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mAP@5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pairs.txt, line 4"), std::string::npos) << r.output;  // skipped
  const nlohmann::json s = read_json(path("out/summary.json"));
  ASSERT_EQ(s["pairs"].size(), 3u);
  EXPECT_EQ(s["skipped"], 1);
  EXPECT_EQ(s["evaluated"], 1);
  EXPECT_TRUE(s["pairs"][0].contains("pose_error"));
  EXPECT_FALSE(s["pairs"][1].contains("pose_error"));
  EXPECT_TRUE(s["pairs"][2].contains("skipped"));
  const nlohmann::json first = read_json(path("out/") + s["pairs"][0]["json"].get<std::string>());
  EXPECT_EQ(first["matches"].size(), first["keypoints0"].size());
  EXPECT_EQ(read_json(path("out/eval_report.json"))["pairs"], 1);
  EXPECT_EQ(read_json(path("out/eval_report.json"))["checkpoint"], path("model.h5"));
}

TEST_F(MatchCli, BadImagesAndFilesNameWhatIsWrong) {
  expect_bad_input(run_cli("match " + path("nope.png") + " " + path("images/b.png") + common() +
                           " --K0 " + K()),
                   {"nope.png", "does not exist"});
  write_text(path("broken.png"), "not a png");
  expect_bad_input(run_cli("match " + path("broken.png") + " " + path("images/b.png") + common() +
                           " --K0 " + K()),
                   {"broken.png", "cannot be decoded"});
  expect_bad_input(run_cli(match_ab() + " --K0 300,abc,1,2"), {"--K0", "field fy", "abc"});
  expect_bad_input(run_cli(match_ab() + " --K0 300,300,1"), {"--K0", "3 values"});
  write_text(path("k.txt"), "K0 300 300 120 90\nK1 300 x 120 90\n");
  expect_bad_input(run_cli(match_ab() + " --intrinsics " + path("k.txt")),
                   {"k.txt, line 2", "field fy"});
  write_text(path("pairs.txt"), pairs_line("a.png", "b.png", true) + "a.png b.png 0 0 1\n");
  expect_bad_input(run_cli("match --pairs " + path("pairs.txt") + " --out " + path("o") + common()),
                   {"pairs.txt, line 2", "5 fields"});
  write_text(path("pairs2.txt"), pairs_line("a.png", "missing.png", false));
  expect_bad_input(run_cli("match --pairs " + path("pairs2.txt") + " --out " + path("o") +
                           common()),
                   {"pairs2.txt, line 1", "missing.png"});
}

TEST_F(MatchCli, TooFewMatchesIsAClearError) {
  expect_bad_input(run_cli("match " + path("images/a.png") + " " + path("images/blank.png") +
                           common() + " --K0 " + K()),
                   {"blank.png", "keypoints"});
}

TEST_F(MatchCli, CheckpointChoiceAndSideChannelsSayWhatToPass) {
  // Without --checkpoint: $OANET_MODEL, else the shipped model (here: this source tree's).
  expect_bad_input(test::run_cli_with_env("OANET_MODEL=" + path("none.h5"),
                                          "match " + path("images/a.png") + " " +
                                              path("images/b.png") + " --K0 " + K()),
                   {"OANET_MODEL=", "none.h5", "is not a file"});
  const CliResult shipped =
      run_cli("match " + path("images/a.png") + " " + path("images/b.png") +
              " --features 300 --device cpu --K0 " + K() + " --json " + path("shipped.json"));
  ASSERT_EQ(shipped.exit_code, 0) << shipped.output;
  std::ifstream report(path("shipped.json"));
  EXPECT_NE(nlohmann::json::parse(report).at("checkpoint").get<std::string>().find(
                std::string("models/") + OANET_DEFAULT_MODEL),
            std::string::npos);
  expect_bad_input(run_cli(match_ab() + " --K0 " + K() + " --checkpoint model.pth"),
                   {"tools/import_pytorch_checkpoint.py"});
  write_tiny_checkpoint(path("ratio.h5"), 1, 2, 0);
  const std::string ratio_model = "match " + path("images/a.png") + " " + path("images/b.png") +
                                  " --features 300 --device cpu --K0 " + K() + " --checkpoint " +
                                  path("ratio.h5");
  expect_bad_input(run_cli(ratio_model + " --use_ratio 0"),
                   {"ratio.h5", "1 side channel", "set use_ratio 2 and use_mutual 0"});
  // Without the options it uses what the checkpoint was trained with.
  EXPECT_EQ(run_cli(ratio_model).exit_code, 0);
}

TEST_F(MatchCli, WithoutIntrinsicsAFundamentalModelGivesFInPixels) {
  // A given essential-mode model without K: the prior (tests/cli/test_match_without_k.cpp).
  const CliResult prior = run_cli(match_ab());
  ASSERT_EQ(prior.exit_code, 0) << prior.output;
  EXPECT_NE(prior.output.find("image 0: prior"), std::string::npos) << prior.output;
  write_tiny_checkpoint(path("fundamental.h5"), 0, -1, -1, true);
  const std::string fundamental = match_ab() + " --checkpoint " + path("fundamental.h5");
  CliResult r = run_cli(fundamental + " --json " + path("f.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("fundamental mode"), std::string::npos) << r.output;
  nlohmann::json j = read_json(path("f.json"));
  EXPECT_EQ(j["mode"], "fundamental");
  EXPECT_FALSE(j["calibrated"].get<bool>());
  EXPECT_FALSE(j.contains("E"));
  EXPECT_FALSE(j.contains("pose"));
  cv::Matx33d F;
  for (int i = 0; i < 9; ++i) F.val[i] = j["F"][i];
  EXPECT_NEAR(cv::norm(F), 1, 1e-9);
  expect_bad_input(run_cli(fundamental + " --ransac"), {"RANSAC (ransac)", "intrinsics"});

  // With the intrinsics as well: E = Kᵀ F K (up to scale and sign) and a pose.
  r = run_cli(fundamental + " --K0 " + K() + " --json " + path("fk.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = read_json(path("fk.json"));
  EXPECT_TRUE(j["calibrated"].get<bool>());
  const cv::Matx33d K(views_.fx, 0, views_.cx, 0, views_.fy, views_.cy, 0, 0, 1);
  cv::Matx33d E;
  for (int i = 0; i < 9; ++i) E.val[i] = j["E"][i], F.val[i] = j["F"][i];
  cv::Matx33d expected = K.t() * F * K;
  expected *= 1 / cv::norm(expected);
  if (expected.dot(E) < 0) expected *= -1;
  EXPECT_LT(cv::norm(expected - E), 1e-9);
  EXPECT_TRUE(j["pose"]["ok"].get<bool>());
}

TEST_F(MatchCli, HerzJesuPairWhenTheSharedDataIsThere) {
  const std::string data = std::string(OANET_SHARED_DIR) + "/data/herzjesu_p8";
  if (!fs::exists(data + "/images/0000.jpg")) GTEST_SKIP() << "no " << data;
  const CliResult r = run_cli("match " + data + "/images/0000.jpg " + data + "/images/0001.jpg" +
                              common() + " --max-size 640 --K0 1379.74,1382.08,760.095,503.155 "
                              "--json " + path("m.json") + " --draw " + path("m.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = read_json(path("m.json"));
  EXPECT_EQ(j["images"][1]["width"], 1536);
  // Scaled to the 1600-pixel default width: 798 + 4 + 798 by round(1024 · 1600 / 3080).
  EXPECT_EQ(png_size(path("m.png")), cv::Size(1600, 532));
}

}  // namespace
}  // namespace oanet::test
