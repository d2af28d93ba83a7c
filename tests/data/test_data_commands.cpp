// `oanet synth`, `oanet dump` and `oanet eval` as a user runs them: exit codes and messages.
// Needs the oanet binary (built with the whole project; skipped when only this suite was built).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/core/checkpoint.h"
#include "host/data/dataset.h"
#include "tests/support/cli_run.h"
#include "tests/support/compare.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::run_cli;
using CommandResult = test::CliResult;

// The JSON file at |path|; a discarded value (and the test fails) when it is not valid JSON.
nlohmann::json read_json(const std::string& path) {
  const nlohmann::json parsed = nlohmann::json::parse(std::ifstream(path), nullptr, false);
  EXPECT_TRUE(parsed.is_object()) << path << " is no JSON object";
  return parsed;
}

class DataCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(OANET_CLI_PATH)) GTEST_SKIP() << "oanet binary not built";
  }
};

TEST_F(DataCommands, SynthIsReproducibleAndEvalWritesTheBaselineReport) {
  test::TempPath a(".h5"), b(".h5"), json(".json");
  const std::string options = " --pairs 6 --points 300 --min-points 200 --seed 9";
  CommandResult r = run_cli("synth " + a.str() + options);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote 6 pairs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("synth ["), std::string::npos) << "final progress line: " << r.output;
  ASSERT_EQ(run_cli("synth " + b.str() + options).exit_code, 0);
  const Dataset da(a.str()), db(b.str());
  ASSERT_EQ(da.size(), 6);
  for (std::int64_t i = 0; i < 6; ++i) EXPECT_EQ(da.record(i).xs, db.record(i).xs) << i;

  r = run_cli("eval " + a.str() + " --baseline-only --json " + json.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mAP@5"), std::string::npos) << r.output;
  const nlohmann::json report = read_json(json.str());
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report.at("pairs"), 6) << report.dump();
  const nlohmann::json& methods = report.at("methods");
  ASSERT_EQ(methods.size(), 1u) << report.dump();  // --baseline-only: no model
  EXPECT_EQ(methods[0].at("name"), "RANSAC") << report.dump();
  EXPECT_TRUE(methods[0].at("map20").is_number()) << report.dump();
  EXPECT_FALSE(report.contains("checkpoint")) << report.dump();
  EXPECT_EQ(report.at("per_pair").size(), 6u) << report.dump();
}

// A small model with random weights: the wiring of checkpoint → CPU backend → evaluator.
TEST_F(DataCommands, EvalRunsACheckpointThroughTheProtocol) {
  test::TempPath data(".h5"), model(".h5"), json(".json");
  ASSERT_EQ(run_cli("synth " + data.str() + " --pairs 3 --points 200 --seed 2").exit_code, 0);
  Checkpoint c;
  c.config.net_channels = 8;
  c.config.clusters = 4;
  c.config.net_depth = 4;
  const ModelTables tables = build_model_tables(c.config);
  c.state.parameters = test::random_vector<float>(tables.parameters.total_size(), 1, -0.3, 0.3);
  c.state.buffers = test::random_vector<float>(tables.buffers.total_size(), 2, 0.5, 1.5);
  save_checkpoint(model.str(), c);
  CommandResult r = run_cli("eval " + data.str() + " --checkpoint " + model.str() +
                            " --device cpu --json " + json.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"OANet ", "OANet + RANSAC", "RANSAC ", "precision"})
    EXPECT_NE(r.output.find(row), std::string::npos) << row << " in " << r.output;
  const nlohmann::json report = read_json(json.str());
  ASSERT_TRUE(report.is_object());
  EXPECT_TRUE(report.at("classification").at("precision").is_number()) << report.dump();
  const nlohmann::json& per_pair = report.at("per_pair");
  ASSERT_EQ(per_pair.size(), 3u) << report.dump();
  for (const nlohmann::json& pair : per_pair)
    EXPECT_TRUE(pair.at("network_ransac").at("rotation_deg").is_number()) << pair.dump();
  // The model takes no side channel: --use-ratio 2 would feed one.
  r = run_cli("eval " + data.str() + " --checkpoint " + model.str() + " --use-ratio 2");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("side channel"), std::string::npos) << r.output;
}

TEST_F(DataCommands, StatsPrintsATableAndJsonOfTheRequestedOutlierRatio) {
  test::TempPath data(".h5");
  ASSERT_EQ(run_cli("synth " + data.str() +
                    " --pairs 5 --points 400 --outlier-min 0.7 --outlier-max 0.7 --seed 2")
                .exit_code,
            0);
  CommandResult r = run_cli("stats " + data.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| statistic | " + data.str() + " |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| pairs | 5 |"), std::string::npos) << r.output;
  r = test::run_cli_stdout("stats --json --max-pairs 3 " + data.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_TRUE(j.is_array() && j.size() == 1) << r.output;
  EXPECT_EQ(j[0]["file"], data.str());
  EXPECT_EQ(j[0]["pairs"], 3);
  // A few mismatches fall inside the label band by chance.
  EXPECT_NEAR(j[0]["outlier_ratio"]["p50"].get<double>(), 0.68, 0.03) << r.output;
  r = run_cli("stats " + data.str() + ".missing");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(data.str() + ".missing"), std::string::npos) << r.output;
}

TEST_F(DataCommands, BadInputsGiveExitCode3WithTheFileNamedAndBadUsageExitCode2) {
  test::TempPath dir("");
  std::filesystem::create_directories(dir.str());
  const std::string pairs = dir.str() + "/pairs.txt";
  std::ofstream(pairs) << "a.png b.png 0 0 1 2 3\n";
  CommandResult r = run_cli("dump " + pairs + " " + dir.str() + "/out.h5");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(pairs + ", line 1: 7 fields"), std::string::npos) << r.output;

  r = run_cli("eval " + dir.str() + "/missing.h5");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(dir.str() + "/missing.h5"), std::string::npos) << r.output;

  EXPECT_EQ(run_cli("synth " + dir.str() + "/x.h5 --outlier-max 1.5").exit_code, 3);
  EXPECT_EQ(run_cli("synth " + dir.str() + "/x.h5 --pairs many").exit_code, 2);
  EXPECT_EQ(run_cli("eval " + dir.str() + "/x.h5 --device tpu").exit_code, 2);
}

}  // namespace
}  // namespace oanet
