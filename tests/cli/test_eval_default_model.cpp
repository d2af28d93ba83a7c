// oanet eval without --checkpoint: the shipped model (resolve_checkpoint: $OANET_MODEL, the
// installed copy, this source tree's models/) runs beside the baseline and is named in the table
// and the JSON report; --baseline-only runs no model; the side channels come from the checkpoint
// unless given, and given ones that disagree are the clear error. The data is a small synthetic
// dump (it has ratio and mutual values, the shipped model's side channels); the CPU reference runs.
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

namespace fs = std::filesystem;

const std::string kShippedModel = std::string(OANET_MODELS_DIR) + "/oanet_strecha_small.h5";

// A folder with data.h5 (3 synthetic pairs of 150–200 matches).
class EvalDefaultModel : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.str());
    SynthOptions synth;
    synth.pairs = 3;
    synth.points = 200;
    synth.min_points = 150;
    synth.seed = 4;
    write_synthetic_dataset(synth, path("data.h5"), {});
  }

  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  // oanet eval on data.h5 on the CPU reference, with |options|, $OANET_MODEL set to |model|.
  CliResult eval(const std::string& model, const std::string& options) const {
    return run_cli_with_env("OANET_MODEL=" + model,
                            "eval " + path("data.h5") + " --device cpu " + options);
  }

  TempPath dir_{""};
};

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in);
}

std::vector<std::string> method_names(const nlohmann::json& report) {
  std::vector<std::string> names;
  for (const nlohmann::json& m : report.at("methods")) names.push_back(m.at("name"));
  return names;
}

void expect_output_has(const CliResult& r, const std::vector<std::string>& parts) {
  for (const std::string& part : parts)
    EXPECT_NE(r.output.find(part), std::string::npos) << "'" << part << "' in " << r.output;
}

TEST_F(EvalDefaultModel, WithoutCheckpointRunsTheModelOanetModelNamesAndRecordsIt) {
  // A copy, so that the path printed can only come from $OANET_MODEL.
  fs::copy_file(kShippedModel, path("chosen.h5"));
  const CliResult r = eval(path("chosen.h5"), "--json " + path("r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_output_has(r, {"Model: " + path("chosen.h5") + "\n", "OANet + RANSAC", "precision"});
  const nlohmann::json report = read_json(path("r.json"));
  EXPECT_EQ(report.at("checkpoint"), path("chosen.h5"));
  EXPECT_EQ(method_names(report), (std::vector<std::string>{"OANet", "OANet + RANSAC",
                                                             "OANet ∩ ratio + RANSAC", "RANSAC"}));
  EXPECT_TRUE(report.at("classification").at("precision").is_number()) << report.dump();
}

TEST_F(EvalDefaultModel, WithoutOanetModelRunsTheShippedModel) {
  // $OANET_MODEL empty: the installed copy where there is one, else this source tree's.
  const CliResult r = eval("", "--max-pairs 1 --json " + path("r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string used = read_json(path("r.json")).at("checkpoint");
  EXPECT_EQ(fs::path(used).filename(), "oanet_strecha_small.h5") << used;
  expect_output_has(r, {"Model: " + used + "\n", "OANet + RANSAC"});
}

TEST_F(EvalDefaultModel, BaselineOnlyRunsNoModel) {
  // No model is even looked for: a $OANET_MODEL naming no file does not matter.
  const CliResult r = eval(path("none.h5"), "--baseline-only --json " + path("r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("Model:"), std::string::npos) << r.output;
  const nlohmann::json report = read_json(path("r.json"));
  EXPECT_FALSE(report.contains("checkpoint")) << report.dump();
  EXPECT_FALSE(report.contains("classification")) << report.dump();
  EXPECT_EQ(method_names(report), std::vector<std::string>{"RANSAC"});
}

TEST_F(EvalDefaultModel, BaselineOnlyWithCheckpointIsAUsageError) {
  const CliResult r = eval(kShippedModel, "--baseline-only --checkpoint " + kShippedModel);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  expect_output_has(r, {"--baseline-only runs no model", "--checkpoint"});
}

TEST_F(EvalDefaultModel, SideChannelsComeFromTheCheckpointUnlessGivenAndMustAgree) {
  // The shipped model takes ratio and mutual (use_ratio 2, use_mutual 2): given, they agree.
  ASSERT_EQ(eval(kShippedModel, "--max-pairs 1 --use_ratio 2 --use_mutual 2").exit_code, 0);
  // --use_ratio 1 would feed one side channel: the error names the model and what to pass.
  const CliResult r = eval(kShippedModel, "--max-pairs 1 --use_ratio 1");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  expect_output_has(r, {kShippedModel, "2 side channel(s)", "set use_ratio 2 and use_mutual 2"});
  // A model trained with use_mutual 2 alone: that is what runs without the flags.
  write_tiny_checkpoint(path("mutual.h5"), 1, 0, 2);
  const CliResult mutual = eval("", "--checkpoint " + path("mutual.h5"));
  EXPECT_EQ(mutual.exit_code, 0) << mutual.output;
  const CliResult refused = eval("", "--checkpoint " + path("mutual.h5") + " --use_mutual 1");
  EXPECT_EQ(refused.exit_code, 3) << refused.output;
  expect_output_has(refused, {"mutual.h5", "set use_ratio 0 and use_mutual 2"});
}

TEST_F(EvalDefaultModel, AnOanetModelNamingNoFileIsTheResolutionError) {
  const CliResult r = eval(path("none.h5"), "");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  expect_output_has(r, {"OANET_MODEL=" + path("none.h5"), "is not a file", "--checkpoint",
                        "--baseline-only"});
}

// The CPU reference checks a pair's shape against the host memory before it allocates
// (host/reference/reference_footprint.h); $OANET_HOST_MEMORY_MIB caps that memory.
TEST_F(EvalDefaultModel, APairBeyondTheHostMemoryIsRefusedNamingTheFileAndPair) {
  const CliResult r = run_cli_with_env("OANET_MODEL=" + kShippedModel + " OANET_HOST_MEMORY_MIB=0",
                                       "eval " + path("data.h5") + " --device cpu");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(path("data.h5") + ": pair 0: N = "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("MiB of host memory for the CPU reference's forward, but 0 MiB are "
                          "available"),
            std::string::npos)
      << r.output;
  const CliResult malformed = run_cli_with_env(
      "OANET_MODEL=" + kShippedModel + " OANET_HOST_MEMORY_MIB=4G",
      "eval " + path("data.h5") + " --device cpu");
  EXPECT_EQ(malformed.exit_code, 3) << malformed.output;
  EXPECT_NE(malformed.output.find("OANET_HOST_MEMORY_MIB must be a whole number of MiB, got '4G'"),
            std::string::npos)
      << malformed.output;
}

}  // namespace
}  // namespace oanet::test
