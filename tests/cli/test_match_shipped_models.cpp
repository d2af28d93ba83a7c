// `oanet match a b` with the shipped models in their own folder (cmake/models.cmake; $OANET_MODEL
// names the default model in this source tree's models/, as an installed oanet finds it in
// share/oanet-vk/models): without K (PNGs carry no EXIF, no --K0/--K1) the fundamental-mode
// model runs, with --K0/--K1 the essential default, and --json says which and why.
// (tests/cli/test_match_without_k.cpp covers the same choice with tiny models in a temp folder.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "host/core/checkpoint.h"
#include "tests/support/cli_run.h"
#include "tests/support/shipped_models.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

class MatchShippedModels : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.str());
    views_ = synthetic_views(320, 240);
    ASSERT_TRUE(cv::imwrite(path("a.png"), views_.image0));
    ASSERT_TRUE(cv::imwrite(path("b.png"), views_.image1));
  }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  // oanet match a.png b.png |options| with the shipped default model; its --json report.
  nlohmann::json match(const std::string& options) const {
    const CliResult r = run_cli_with_env("OANET_MODEL=" + default_model_path(),
                                         "match " + path("a.png") + " " + path("b.png") +
                                             " --features 500 --device cpu --json " +
                                             path("m.json") + " " + options);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(path("m.json"));
    return in.good() ? nlohmann::json::parse(in) : nlohmann::json();
  }
  std::string K() const {
    std::ostringstream s;
    s << views_.fx << "," << views_.fy << "," << views_.cx << "," << views_.cy;
    return s.str();
  }

  TempPath dir_{""};
  SyntheticViews views_;
};

// The shipped model of use_fundamental |fundamental|.
std::string shipped_model(bool fundamental) {
  for (const std::string& p : shipped_model_paths())
    if (load_checkpoint(p).config.use_fundamental == fundamental) return p;
  ADD_FAILURE() << "no shipped model with use_fundamental " << fundamental;
  return "";
}

TEST_F(MatchShippedModels, WithoutKTheFundamentalModelRuns) {
  const nlohmann::json j = match("");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["checkpoint"], shipped_model(true));
  EXPECT_EQ(fs::path(j["checkpoint"].get<std::string>()).filename(), "oanet_v2_fundamental.h5");
  EXPECT_EQ(j["mode"], "fundamental");
  EXPECT_EQ(j["model_choice"],
            "the fundamental-mode model shipped next to the default one: an image has no K");
  EXPECT_FALSE(j["calibrated"].get<bool>());
  for (const auto& image : j["images"]) EXPECT_EQ(image["K_source"], "none");
  EXPECT_EQ(j["F"].size(), 9u);
  EXPECT_FALSE(j.contains("E"));
}

TEST_F(MatchShippedModels, WithKTheEssentialDefaultRuns) {
  const nlohmann::json j = match("--K0 " + K() + " --K1 " + K());
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["checkpoint"], default_model_path());
  EXPECT_EQ(j["checkpoint"], shipped_model(false));
  EXPECT_EQ(j["mode"], "essential");
  EXPECT_EQ(j["model_choice"], "the default model");
  EXPECT_TRUE(j["calibrated"].get<bool>());
  for (const auto& image : j["images"]) EXPECT_EQ(image["K_source"], "given");
  EXPECT_TRUE(j.contains("E"));
}

}  // namespace
}  // namespace oanet::test
