// oanet eval's "F against the ground truth": a fundamental-mode checkpoint gives finite figures
// for every method in the table and the JSON report, and --baseline-only gives the F-RANSAC rows
// alone. The data is a small synthetic dump (it has intrinsics and ratios); the CPU reference runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/data/synthetic_pairs.h"
#include "tests/support/cli_run.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

class EvalFundamentalError : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_.str());
    SynthOptions synth;
    synth.pairs = 3;
    synth.points = 200;
    synth.min_points = 150;
    synth.outlier_min = synth.outlier_max = 0.5;
    synth.seed = 8;
    write_synthetic_dataset(synth, path("data.h5"), {});
  }

  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }

  // The "fundamental" object of the report, after checking each row's figures are finite.
  nlohmann::json fundamental_report(const CliResult& r, std::size_t methods) const {
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("F against the ground truth (3 pairs)"), std::string::npos) << r.output;
    std::ifstream in(path("r.json"));
    const nlohmann::json f = nlohmann::json::parse(in).at("fundamental");
    EXPECT_EQ(f.at("pairs"), 3);
    EXPECT_EQ(f.at("methods").size(), methods) << f.dump();
    for (const nlohmann::json& m : f.at("methods")) {
      EXPECT_TRUE(m.at("median_px").is_number()) << m.dump();
      EXPECT_TRUE(m.at("mean_px").is_number()) << m.dump();
      EXPECT_EQ(m.at("pairs").get<int>() + m.at("pairs_without_f").get<int>(), 3) << m.dump();
    }
    return f;
  }

  TempPath dir_{""};
};

TEST_F(EvalFundamentalError, AFundamentalModeCheckpointGivesFiniteFiguresForEveryMethod) {
  write_tiny_checkpoint(path("f.h5"), 0, -1, -1, /*fundamental=*/true);
  const CliResult r = run_cli("eval " + path("data.h5") + " --device cpu --checkpoint " +
                              path("f.h5") + " --json " + path("r.json"));
  const nlohmann::json f = fundamental_report(r, 5);
  std::vector<std::string> names;
  for (const nlohmann::json& m : f.at("methods")) names.push_back(m.at("name"));
  EXPECT_EQ(names, (std::vector<std::string>{"OANet", "OANet + F-RANSAC", "ratio + F-RANSAC",
                                             "F-RANSAC", "ground truth F"}));
  EXPECT_NE(r.output.find("fundamental mode"), std::string::npos) << r.output;
  // The F-RANSAC baselines on synthetic matches with 50 % outliers land within a few pixels.
  EXPECT_LT(f.at("methods")[3].at("median_px").get<double>(), 5.0) << f.dump();
  std::ifstream in(path("r.json"));
  const nlohmann::json pair = nlohmann::json::parse(in).at("per_pair")[0].at("fundamental");
  for (const char* key : {"inliers", "network_px", "network_ransac_px", "ratio_ransac_px",
                          "ransac_px", "ground_truth_px"})
    EXPECT_TRUE(pair.contains(key)) << key << " in " << pair.dump();
}

TEST_F(EvalFundamentalError, BaselineOnlyGivesTheFRansacRows) {
  const CliResult r =
      run_cli("eval " + path("data.h5") + " --baseline-only --json " + path("r.json"));
  const nlohmann::json f = fundamental_report(r, 3);
  EXPECT_EQ(f.at("methods")[0].at("name"), "ratio + F-RANSAC");
  EXPECT_NE(r.output.find("\nF-RANSAC   "), std::string::npos) << r.output;
}

}  // namespace
}  // namespace oanet::test
