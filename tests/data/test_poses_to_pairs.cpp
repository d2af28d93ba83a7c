// tools/poses_to_pairs.py: a photo collection's poses.txt as a GT pairs file that host/data's
// reader takes back with the relative pose of each pair, coinciding centres left out, and bad
// lines named with exit 3. Needs python3; skipped without.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <numbers>
#include <string>

#include "host/data/pairs_file.h"
#include "tests/support/cli_run.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

const std::string kTool = std::string(OANET_TEST_FIXTURES_DIR) + "/../../tools/poses_to_pairs.py";

struct Pose {
  Eigen::Quaterniond q;
  Eigen::Vector3d t;
};

std::string pose_line(const std::string& name, const Pose& p) {
  char line[512];
  std::snprintf(line, sizeof line,
                "%s 700 710 319.5 239.5 %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", name.c_str(),
                p.q.w(), p.q.x(), p.q.y(), p.q.z(), p.t.x(), p.t.y(), p.t.z());
  return line;
}

class PosesToPairs : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::run_shell("python3 -c pass 2>/dev/null").exit_code != 0) GTEST_SKIP() << "no python3";
  }
  test::CliResult convert(const std::string& text) {
    std::ofstream(poses_.str()) << text;
    return test::run_shell("python3 " + kTool + " " + poses_.str() + " " + pairs_.str() + " 2>&1");
  }
  test::TempPath poses_{".txt"}, pairs_{".txt"};
};

TEST_F(PosesToPairs, WritesTheRelativePoseOfEveryPairAndLeavesOutCoincidingCentres) {
  const Pose a{Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
               Eigen::Vector3d(0.5, -1, 2)};
  const Pose b{Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 1, 0.2).normalized())),
               Eigen::Vector3d(-2, 0.3, 1)};
  // c has a's centre (another orientation): no epipolar geometry with a.
  const Eigen::Quaterniond qc(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d centre_a = -(a.q.toRotationMatrix().transpose() * a.t);
  const Pose c{qc, -(qc.toRotationMatrix() * centre_a)};
  const test::CliResult r = convert("# a comment\n" + pose_line("a.jpg", a) +
                                    pose_line("b.jpg", b) + pose_line("c.jpg", c));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 pairs of 3 images"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 pairs with coinciding centres"), std::string::npos) << r.output;
  const std::vector<PairEntry> pairs = read_pairs_file(pairs_.str());
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].image0, "a.jpg");
  EXPECT_EQ(pairs[0].image1, "b.jpg");
  EXPECT_EQ(pairs[1].image0, "b.jpg");
  EXPECT_EQ(pairs[1].image1, "c.jpg");
  const Eigen::Matrix3d Ra = a.q.toRotationMatrix(), Rb = b.q.toRotationMatrix();
  const Eigen::Matrix3d R = Rb * Ra.transpose();
  const Eigen::Vector3d t = b.t - R * a.t;
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(pairs[0].R[i], R(i / 3, i % 3), 1e-12) << i;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(pairs[0].t[i], t[i], 1e-12) << i;
  const std::array<double, 9> K = {700, 0, 319.5, 0, 710, 239.5, 0, 0, 1};
  EXPECT_EQ(pairs[0].K0, K);
  EXPECT_EQ(pairs[1].K1, K);
}

// A ring of 6 inward cameras 30° apart in two captures: --group pairs within a capture only,
// --max-rotation keeps the pairs that turn less, --max-pairs-per-image the least turned ones.
TEST_F(PosesToPairs, SelectsPairsByCaptureRotationAndPerImageCap) {
  std::string text;
  for (const char* capture : {"c1", "c2"})
    for (int i = 0; i < 6; ++i) {
      // World-to-camera: turned by 30° i about y, the centre 3 units from the ring's centre.
      const Eigen::Quaterniond q(
          Eigen::AngleAxisd(i * std::numbers::pi / 6, Eigen::Vector3d::UnitY()));
      text += pose_line(std::string(capture) + "__camera" + std::to_string(i) + ".jpg",
                        Pose{q, Eigen::Vector3d(0, 0, 3)});
    }
  const auto pairs_with = [&](const std::string& options) {
    std::ofstream(poses_.str()) << text;
    const test::CliResult r = test::run_shell("python3 " + kTool + " " + options + " " +
                                              poses_.str() + " " + pairs_.str() + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_pairs_file(pairs_.str());
  };
  // Different captures at the same camera share a centre: left out without --group too.
  EXPECT_EQ(pairs_with("").size(), 2 * 15 + 6 * 5);
  const std::vector<PairEntry> grouped = pairs_with("--group '^(.*)__camera'");
  EXPECT_EQ(grouped.size(), 2 * 15u);
  for (const PairEntry& p : grouped) EXPECT_EQ(p.image0.substr(0, 2), p.image1.substr(0, 2));
  const std::vector<PairEntry> near = pairs_with("--group '^(.*)__camera' --max-rotation 45");
  EXPECT_EQ(near.size(), 2 * 5u);  // 0-1, 1-2, ..., 4-5 in each capture
  // Up to 75° (the 30° and 60° neighbours), one pair an image: each keeps its 30° neighbour.
  EXPECT_EQ(pairs_with("--group '^(.*)__camera' --max-rotation 75").size(), 2 * 9u);
  const std::vector<PairEntry> capped =
      pairs_with("--group '^(.*)__camera' --max-rotation 75 --max-pairs-per-image 1");
  EXPECT_EQ(capped.size(), 2 * 5u);
  std::ofstream(poses_.str()) << text;
  const test::CliResult no_group = test::run_shell("python3 " + kTool + " --group 'x(y)' " +
                                                   poses_.str() + " " + pairs_.str() + " 2>&1");
  EXPECT_EQ(no_group.exit_code, 3) << no_group.output;
  EXPECT_NE(no_group.output.find("does not match"), std::string::npos) << no_group.output;
}

TEST_F(PosesToPairs, BadLinesAreNamedWithExitCode3) {
  const Pose a{Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0)};
  const std::string good = pose_line("a.jpg", a);
  const auto expect_refused = [&](const std::string& text, const std::string& says) {
    const test::CliResult r = convert(text);
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
  };
  expect_refused(good + "b.jpg 700 710 319.5 239.5 1 0 0 0 1 2\n", ":2: 11 fields");
  expect_refused(good + "b.jpg 700 710 319.5 239.5 2 0 0 0 1 2 3\n", ":2: the quaternion has norm");
  expect_refused(good + "b.jpg 700 710 319.5 239.5 1 0 0 0 nan 2 3\n", ":2: a value is not finite");
  expect_refused(good + good, ":2: image a.jpg is listed twice");
  expect_refused(good, "fewer than 2 poses");
}

}  // namespace
}  // namespace oanet
