// `oanet dump` pieces: the pairs-file parser, normalization by K, image errors, and an end-to-end
// dump of a generated textured image pair related by a known plane-induced homography.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "host/data/dataset.h"
#include "host/data/pairs_file.h"
#include "host/data/pixel_scaling.h"
#include "host/data/real_pair_dump.h"
#include "host/data/sift_matching.h"
#include "host/eval/evaluator.h"
#include "tests/support/compare.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::expect_error_naming;
using test::TempPath;

std::string pair_line(const std::string& a, const std::string& b, const std::array<double, 9>& K,
                      const std::array<double, 9>& R, const std::array<double, 3>& t) {
  std::ostringstream o;
  o.precision(12);
  o << a << " " << b << " 0 0";
  for (int k = 0; k < 2; ++k)
    for (double v : K) o << " " << v;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) o << " " << R[r * 3 + c];
    o << " " << t[r];
  }
  o << " 0 0 0 1\n";
  return o.str();
}

const std::array<double, 9> kK = {400, 0, 159.5, 0, 410, 119.5, 0, 0, 1};
const std::array<double, 9> kIdentity = {1, 0, 0, 0, 1, 0, 0, 0, 1};

TEST(PairsFile, ParsesTheSuperGlueFormat) {
  const std::string text = "# comment\n\n" + pair_line("a.png", "b.png", kK, kIdentity, {1, 2, 3});
  const std::vector<PairEntry> pairs = parse_pairs(text, "pairs.txt");
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].image0, "a.png");
  EXPECT_EQ(pairs[0].image1, "b.png");
  EXPECT_EQ(pairs[0].line, 3);
  EXPECT_EQ(pairs[0].K1, kK);
  EXPECT_EQ(pairs[0].R, kIdentity);
  EXPECT_EQ(pairs[0].t, (std::array<double, 3>{1, 2, 3}));
}

TEST(PairsFileBadInput, WrongFieldCountsNumbersAndRotationsNameFileAndLine) {
  const std::string good = pair_line("a.png", "b.png", kK, kIdentity, {1, 0, 0});
  expect_error_naming([&] { parse_pairs(good + "a.png b.png 0 0 1 2 3\n", "p.txt"); },
                      {"p.txt", "line 2", "7 fields", "38"});
  std::string extra = good;
  extra.insert(extra.size() - 1, " 5");
  expect_error_naming([&] { parse_pairs(extra, "p.txt"); }, {"p.txt", "line 1", "39 fields"});
  std::string word = good;
  word.replace(word.find(" 400 "), 5, " abc ");
  expect_error_naming([&] { parse_pairs(word, "p.txt"); }, {"p.txt", "line 1", "field 4", "abc"});
  std::string rotated = good;
  rotated.replace(rotated.find(" 0 0 "), 5, " 1 0 ");
  expect_error_naming([&] { parse_pairs(rotated, "p.txt"); }, {"p.txt", "line 1", "EXIF"});
  expect_error_naming([&] { parse_pairs("\n# only comments\n", "p.txt"); }, {"p.txt", "no pairs"});
  expect_error_naming([&] { read_pairs_file("/nonexistent/pairs.txt"); },
                      {"/nonexistent/pairs.txt"});
}

// A folder said "no pairs in the file" (issue #30); a FIFO would block the read.
TEST(PairsFileBadInput, AFolderOrFifoIsNotAPairsFile) {
  const TempPath folder("_dir");
  std::filesystem::create_directories(folder.str());
  expect_error_naming([&] { read_pairs_file(folder.str()); }, {folder.str(), "a folder"});
  const std::string fifo = folder.str() + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_error_naming([&] { read_pairs_file_without_ground_truth(fifo); },
                      {fifo, "not a regular file"});
}

// A 100 kB name (issue #30: a filesystem error without the file) says the system's reason.
TEST(RealDumpBadInput, AnImageNameTooLongForTheSystemIsNamed) {
  const std::string name(100000, 'a');
  expect_error_naming([&] { load_image(name + ".png"); }, {name, "File name too long"});
}

TEST(RealDump, NormalizesByTheAbsoluteIntrinsics) {
  double x = 0, y = 0;
  normalize_point(kK, 159.5, 119.5, x, y);
  EXPECT_EQ(x, 0.0);
  EXPECT_EQ(y, 0.0);
  normalize_point(kK, 559.5, 529.5, x, y);
  EXPECT_DOUBLE_EQ(x, 1.0);
  EXPECT_DOUBLE_EQ(y, 1.0);
}

TEST(RealDumpBadInput, MissingAndUndecodableImagesAreNamed) {
  TempPath dir("");
  std::filesystem::create_directories(dir.str());
  const std::string garbage = dir.str() + "/broken.png";
  std::ofstream(garbage) << "this is not a png";
  expect_error_naming([&] { load_image(dir.str() + "/none.png"); }, {"none.png", "does not exist"});
  expect_error_naming([&] { load_image(garbage); }, {"broken.png", "cannot be decoded"});
  // Through the dump: the missing image is named with its folder.
  const std::vector<PairEntry> pairs =
      parse_pairs(pair_line("none.png", "broken.png", kK, kIdentity, {1, 0, 0}), "p.txt");
  expect_error_naming(
      [&] { write_real_dataset(pairs, "p.txt", dir.str(), dir.str() + "/out.h5", {}, {}); },
      {"p.txt, line 1", dir.str() + "/none.png", "does not exist"});
}

// A textured fronto-parallel plane at depth 4 seen by camera 0, and the same plane from camera 1
// (X1 = R X0 + t): image 1 = image 0 warped by H = K (R + t nᵀ / d) K⁻¹.
cv::Mat textured_image(std::uint32_t seed) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(128, 128, 128));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, 319), y(0, 239), r(3, 18), c(0, 255);
  for (int k = 0; k < 350; ++k) {
    const cv::Scalar colour(c(rng), c(rng), c(rng));
    if (k % 2)
      cv::circle(img, {x(rng), y(rng)}, r(rng), colour, cv::FILLED);
    else
      cv::rectangle(img, cv::Rect(x(rng), y(rng), r(rng), r(rng)), colour, cv::FILLED);
  }
  cv::GaussianBlur(img, img, {3, 3}, 0.8);
  return img;
}

// A generated planar scene seen from two poses: images a.png, b.png in |dir|/images and a pairs
// file (the pair, then a zero-baseline pair) at the returned path.
struct PlanarPair {
  std::string pairs_path;
  std::array<double, 3> t{};
};

PlanarPair write_planar_pair(const std::string& dir) {
  std::filesystem::create_directories(dir + "/images");
  const double depth = 4, angle = 4 * 3.14159265358979 / 180;
  const std::array<double, 9> R = {std::cos(angle),  0, std::sin(angle), 0, 1, 0,
                                   -std::sin(angle), 0, std::cos(angle)};
  const std::array<double, 3> t = {-0.4, 0.05, 0.1};
  cv::Mat K(3, 3, CV_64F, const_cast<double*>(kK.data()));
  cv::Mat Rm(3, 3, CV_64F, const_cast<double*>(R.data()));
  cv::Mat tn =
      (cv::Mat_<double>(3, 3) << 0, 0, t[0] / depth, 0, 0, t[1] / depth, 0, 0, t[2] / depth);
  const cv::Mat H = K * (Rm + tn) * K.inv();
  const cv::Mat image0 = textured_image(5);
  cv::Mat image1;
  cv::warpPerspective(image0, image1, H, image0.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(128, 128, 128));
  cv::imwrite(dir + "/images/a.png", image0);
  cv::imwrite(dir + "/images/b.png", image1);
  PlanarPair pair{dir + "/pairs.txt", t};
  std::ofstream(pair.pairs_path) << pair_line("a.png", "b.png", kK, R, t)
                                 << pair_line("a.png", "a.png", kK, kIdentity, {0, 0, 0});
  return pair;
}

// Confident matches (ratio < 0.8 and mutual) are mostly true under the pose, and the RANSAC
// baseline on the dumped pair finds the pose within |max_error_deg|.
void expect_consistent_labels(const std::string& dump, double max_error_deg) {
  Dataset d(dump);
  ASSERT_EQ(d.size(), 1);
  const PairRecord r = d.record(0);
  int confident = 0, confident_inliers = 0;
  for (std::int64_t i = 0; i < r.points; ++i) {
    if (r.ratios[i] < 0.8f && r.mutuals[i] > 0.5f) {
      ++confident;
      confident_inliers += r.ys[i] < 1e-4f;
    }
  }
  EXPECT_GT(confident, 50);
  EXPECT_GT(confident_inliers, 0.9 * confident);
  Evaluator ev(dump);
  const PairResult res = ev.add_baseline(d.pair(0));
  EXPECT_LT(std::max(res.ransac.rotation, res.ransac.translation) * 180 / 3.14159265,
            max_error_deg);
}

TEST(RealDump, GeneratedPlanarPairGivesLabelsConsistentWithThePose) {
  TempPath dir("");
  const PlanarPair planar = write_planar_pair(dir.str());
  const std::string out = dir.str() + "/dump.h5";
  const DumpSummary summary = write_real_dataset(read_pairs_file(planar.pairs_path),
                                                 planar.pairs_path, dir.str() + "/images", out,
                                                 {}, {});
  EXPECT_EQ(summary.written, 1);
  ASSERT_EQ(summary.skipped.size(), 1u);  // the zero-baseline pair, named by its line
  EXPECT_NE(summary.skipped[0].find("line 2"), std::string::npos);

  Dataset d(out);
  ASSERT_EQ(d.size(), 1);
  const PairRecord r = d.record(0);
  EXPECT_GT(r.points, 200);
  EXPECT_LE(r.points, 2100);  // 2000 SIFT features (OpenCV may keep a few more on ties)
  EXPECT_EQ(r.cx1, 159.5f);
  EXPECT_EQ(r.f2[1], 410.0f);
  const double norm_t = std::hypot(planar.t[0], planar.t[1], planar.t[2]);
  EXPECT_NEAR(r.t[0], planar.t[0] / norm_t, 1e-6);
  expect_consistent_labels(out, 5.0);
}

TEST(RealDump, MaxSizeDetectsOnTheSmallerImageAndKeepsOriginalPixels) {
  EXPECT_EQ(downscale_factor(320, 240, 0), 1.0);
  EXPECT_EQ(downscale_factor(320, 240, 320), 1.0);
  EXPECT_EQ(downscale_factor(240, 320, 160), 0.5);
  EXPECT_EQ(unscale_coordinate(0.0, 0.5), 0.5);  // the centre of the first 2×2 block
  EXPECT_EQ(unscale_coordinate(-0.5, 0.5), -0.5);  // the image edge stays the edge

  TempPath dir("");
  const PlanarPair planar = write_planar_pair(dir.str());
  SiftOptions half;
  half.max_size = 200;  // 320×240 → 200×150
  const ImageFeatures full = extract_sift(load_image(dir.str() + "/images/a.png"), {}, "a");
  const ImageFeatures small = extract_sift(load_image(dir.str() + "/images/a.png"), half, "a");
  EXPECT_LT(small.points.size(), full.points.size());  // fewer details at the smaller size
  float max_x = 0, max_y = 0;
  for (const cv::Point2f& p : small.points) {
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  EXPECT_GT(max_x, 250.f);  // beyond the 200-pixel-wide downscaled frame: original pixels
  EXPECT_LE(max_x, 320.f);
  EXPECT_LE(max_y, 240.f);
  const std::string out = dir.str() + "/dump.h5";
  write_real_dataset(read_pairs_file(planar.pairs_path), planar.pairs_path,
                     dir.str() + "/images", out, half, {});
  expect_consistent_labels(out, 5.0);
}

// Optional: the real Herz-Jesu pair 0000-0001 of ../shared/data, when present.
TEST(RealDumpShared, HerzJesuClosestPairGivesAnAccurateRansacPose) {
  const std::string folder = test::shared_path("data/herzjesu_p8");
  if (folder.empty()) GTEST_SKIP() << "../shared/data not present";
  std::vector<PairEntry> pairs = read_pairs_file(folder + "/pairs_with_gt.txt");
  pairs.resize(1);
  TempPath out(".h5");
  write_real_dataset(pairs, folder + "/pairs_with_gt.txt", folder + "/images", out.str(), {}, {});
  Dataset d(out.str());
  const Sample s = d.pair(0);
  int inliers = 0;
  for (float y : s.ys) inliers += y < 1e-4f;
  EXPECT_GT(inliers, s.points / 5);  // the README's check finds 62–91% among ratio-tested ones
  Evaluator ev(out.str());
  const PairResult r = ev.add_baseline(s);
  EXPECT_LT(std::max(r.ransac.rotation, r.ransac.translation) * 180 / 3.14159265, 2.0);
}

}  // namespace
}  // namespace oanet
