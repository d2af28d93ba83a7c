// `oanet match` over a folder (--images DIR --exhaustive / --sequential K): one report per pair
// in the layout of --pairs, the summary's extraction counter (each image once) and time per
// stage, the same per-pair results at any --batch, and the usage errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/cli_run.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

class MatchCollection : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(path("images"));
    const SyntheticViews v = synthetic_views(240, 180, 1), w = synthetic_views(240, 180, 2);
    ASSERT_TRUE(cv::imwrite(path("images/a.png"), v.image0));
    ASSERT_TRUE(cv::imwrite(path("images/b.png"), v.image1));
    ASSERT_TRUE(cv::imwrite(path("images/c.png"), w.image0));
    ASSERT_TRUE(cv::imwrite(path("images/d.png"), w.image1));
    std::ofstream(path("images/notes.txt")) << "not an image";
    write_tiny_checkpoint(path("model.h5"));
  }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  CliResult match(const std::string& options) const {
    return run_cli("match --images " + path("images") + " --checkpoint " + path("model.h5") +
                   " --features 300 --device cpu " + options);
  }
  nlohmann::json read(const std::string& name) const {
    std::ifstream in(path(name));
    return nlohmann::json::parse(in);
  }
  TempPath dir_{""};
};

TEST_F(MatchCollection, ExhaustiveExtractsEachImageOnceAndBatchingKeepsTheResults) {
  CliResult r = match("--exhaustive --out " + path("b3") + " --batch 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("features: 4 images, 4 extractions (each image once)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("pairs/s"), std::string::npos) << r.output;
  const nlohmann::json s = read("b3/summary.json");
  ASSERT_EQ(s["pairs"].size(), 6u);
  EXPECT_EQ(s["extractions"]["total"], 4);
  for (const auto& [image, count] : s["extractions"]["per_image"].items())
    EXPECT_EQ(count, 1) << image;
  EXPECT_EQ(s["batch"], 3);
  EXPECT_LT(s["batches"].get<int>(), 6);  // a's three pairs share its N
  for (const char* stage : {"wall", "extraction", "matching", "network", "geometry", "output"})
    EXPECT_GT(s["timings_s"][stage].get<double>(), 0) << stage;
  EXPECT_EQ(s["pairs"][0]["json"], "line1_a_b.json");
  EXPECT_EQ(s["pairs"][5]["json"], "line6_c_d.json");

  r = match("--exhaustive --out " + path("b1") + " --batch 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& pair : s["pairs"]) {
    const std::string name = pair["json"];
    const nlohmann::json batched = read("b3/" + name), single = read("b1/" + name);
    EXPECT_EQ(batched["matches"], single["matches"]) << name;
    EXPECT_EQ(batched["F"], single["F"]) << name;
    EXPECT_EQ(batched["images"][0]["K_source"], "prior") << name;
  }
}

TEST_F(MatchCollection, SequentialPairsEachImageWithItsNext) {
  const CliResult r = match("--sequential 1 --out " + path("seq"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json s = read("seq/summary.json");
  ASSERT_EQ(s["pairs"].size(), 3u);
  EXPECT_EQ(s["pairs"][1]["image0"], "b.png");
  EXPECT_EQ(s["pairs"][1]["image1"], "c.png");
}

TEST_F(MatchCollection, UsageErrorsSayWhatToGive) {
  const CliResult no_folder = run_cli("match --exhaustive --out " + path("o") + " --checkpoint " +
                                      path("model.h5"));
  EXPECT_EQ(no_folder.exit_code, 2) << no_folder.output;
  EXPECT_NE(no_folder.output.find("--images DIR"), std::string::npos) << no_folder.output;
  std::ofstream(path("pairs.txt")) << "a.png b.png\n";
  const CliResult two = match("--exhaustive --pairs " + path("pairs.txt") + " --out " + path("o"));
  EXPECT_EQ(two.exit_code, 2) << two.output;
  EXPECT_NE(two.output.find("one of --pairs, --exhaustive and --sequential"), std::string::npos)
      << two.output;
}

}  // namespace
}  // namespace oanet::test
