// oanet eval's ratio-test row, --logit-threshold and --pr-curve against what this test computes
// from the run's own --save-predictions and the dump: the matches each RANSAC row must take, and
// the precision and recall of every threshold. The shipped model (ratio and mutual side channels,
// so it sees every match) runs on the CPU on a small synthetic dump.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "host/data/dataset.h"
#include "host/data/synthetic_pairs.h"
#include "host/eval/metrics.h"
#include "host/eval/pose_error.h"
#include "host/eval/pose_estimation.h"
#include "host/eval/prediction_file.h"
#include "tests/support/cli_run.h"
#include "tests/support/file_bytes.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

namespace fs = std::filesystem;

const std::string kShippedModel = std::string(OANET_MODELS_DIR) + "/oanet_strecha_small.h5";
constexpr std::int64_t kPairs = 4;

// One evaluated pair as this test sees it: the dump's pair and the network's last-stage logits.
struct SeenPair {
  Sample sample;                // every match, in the dump's order
  std::vector<float> ratios;    // the dump's, by the saved rows
  std::vector<double> logits;   // last stage
  std::vector<double> xs;
};

class EvalThresholdCurve : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.str());
    SynthOptions synth;
    synth.pairs = kPairs;
    synth.points = 220;
    synth.min_points = 180;
    synth.seed = 9;
    write_synthetic_dataset(synth, path("data.h5"), {});
  }

  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }

  test::CliResult eval(const std::string& options) const {
    return test::run_cli("eval " + path("data.h5") + " --device cpu --checkpoint " +
                         kShippedModel + " " + options);
  }

  // The pairs of a run that wrote --save-predictions |predictions|.
  std::vector<SeenPair> seen_pairs(const std::string& predictions) const {
    DataOptions options;
    options.use_ratio = options.use_mutual = 2;  // the shipped model's: no match is dropped
    const Dataset data(path("data.h5"), options);
    const Hdf5File file(predictions, Hdf5File::Mode::kRead);
    const std::int64_t stages = read_prediction_info(file).stages;
    std::vector<SeenPair> pairs;
    for (std::int64_t i = 0; i < kPairs; ++i) {
      SeenPair p;
      p.sample = data.pair(i);
      const SavedPrediction saved = read_saved_prediction(file, i);
      const PairRecord record = data.record(i);
      EXPECT_EQ(saved.points, record.points) << "the network sees every match, pair " << i;
      for (const std::int64_t row : saved.rows) p.ratios.push_back(record.ratios.at(row));
      p.logits.assign(saved.logits.begin() + (stages - 1) * saved.points, saved.logits.end());
      p.xs.assign(p.sample.xs.begin(), p.sample.xs.end());  // essential mode: normalized
      pairs.push_back(std::move(p));
    }
    return pairs;
  }

  test::TempPath dir_{""};
};

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in);
}

const nlohmann::json& method(const nlohmann::json& report, const std::string& name) {
  for (const nlohmann::json& m : report.at("methods"))
    if (m.at("name") == name) return m;
  throw std::runtime_error("no method '" + name + "' in " + report.dump());
}

// The pose error of RANSAC on the matches of |p| that |keep|(i) selects.
template <class Keep>
PoseError ransac_error(const SeenPair& p, Keep keep) {
  std::vector<bool> mask(p.logits.size());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = keep(i);
  const PoseEstimate e = pose_from_ransac(p.xs, mask);
  if (!e.ok) return failed_pose_error();
  std::array<double, 9> R{};
  std::array<double, 3> t{};
  std::copy(p.sample.R.begin(), p.sample.R.end(), R.begin());
  std::copy(p.sample.t.begin(), p.sample.t.end(), t.begin());
  return pose_error(R, t, e.R, e.t);
}

double deg(double radians) { return radians * 180 / std::numbers::pi; }

// Every pair's |field| of |report| is |errors|' (the JSON prints 10 digits), and the method
// |name|'s mAP is theirs.
void expect_row(const nlohmann::json& report, const std::string& field, const std::string& name,
                const std::vector<PoseError>& errors) {
  std::vector<double> max_deg;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    const nlohmann::json& pair = report.at("per_pair").at(i).at(field);
    EXPECT_NEAR(pair.at("rotation_deg"), deg(errors[i].rotation), 1e-8) << field << " " << i;
    EXPECT_NEAR(pair.at("translation_deg"), deg(errors[i].translation), 1e-8) << field << " " << i;
    max_deg.push_back(deg(std::max(errors[i].rotation, errors[i].translation)));
  }
  const PoseAccuracy expected = pose_accuracy(max_deg);
  const nlohmann::json& m = method(report, name);
  EXPECT_NEAR(m.at("map5"), expected.map5, 1e-9) << name;
  EXPECT_NEAR(m.at("map10"), expected.map10, 1e-9) << name;
  EXPECT_NEAR(m.at("map20"), expected.map20, 1e-9) << name;
}

TEST_F(EvalThresholdCurve, RatioTestRowIsRansacOnTheMatchesAboveTAndBelowTheRatioTest) {
  for (const std::string T : {"0", "1.5"}) {
    const double t = std::stod(T);
    const test::CliResult r = eval("--logit-threshold " + T + " --json " + path("r.json") +
                                   " --save-predictions " + path("p.h5"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("OANet ∩ ratio + RANSAC"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("RANSAC on the network's matches with logit >= " + T + "; "),
              std::string::npos)
        << r.output;
    const nlohmann::json report = read_json(path("r.json"));
    EXPECT_EQ(report.at("protocol").at("ransac_logit_threshold"), t);
    EXPECT_EQ(report.at("protocol").at("ratio_test_threshold"), 0.8);
    std::vector<PoseError> both, logit_only;
    std::int64_t removed_by_ratio = 0;
    for (const SeenPair& p : seen_pairs(path("p.h5"))) {
      both.push_back(ransac_error(p, [&](std::size_t i) {
        return p.logits[i] >= t && p.ratios[i] < 0.8f;
      }));
      logit_only.push_back(ransac_error(p, [&](std::size_t i) { return p.logits[i] >= t; }));
      for (std::size_t i = 0; i < p.logits.size(); ++i)
        removed_by_ratio += p.logits[i] >= t && !(p.ratios[i] < 0.8f);
    }
    EXPECT_GT(removed_by_ratio, 0) << "the fixture must make the two rows differ";
    expect_row(report, "network_ratio_ransac", "OANet ∩ ratio + RANSAC", both);
    expect_row(report, "network_ransac", "OANet + RANSAC", logit_only);
  }
}

TEST_F(EvalThresholdCurve, LogitThresholdZeroIsThePublishedProtocolExactly) {
  const test::CliResult plain = eval("--json " + path("plain.json") + " --save-predictions " +
                                     path("p.h5"));
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  const test::CliResult zero = eval("--logit-threshold 0 --json " + path("zero.json"));
  ASSERT_EQ(zero.exit_code, 0) << zero.output;
  EXPECT_EQ(test::file_bytes(path("plain.json")), test::file_bytes(path("zero.json")));
  // The published selection, written as the published code has it: logit ≥ max(0, min logit).
  std::vector<PoseError> published;
  for (const SeenPair& p : seen_pairs(path("p.h5"))) {
    const double floor = std::max(0.0, *std::min_element(p.logits.begin(), p.logits.end()));
    published.push_back(ransac_error(p, [&](std::size_t i) { return p.logits[i] >= floor; }));
  }
  expect_row(read_json(path("plain.json")), "network_ransac", "OANet + RANSAC", published);
}

// The CSV of --pr-curve as threshold → column → value.
std::map<double, std::map<std::string, double>> read_curve(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> columns;
  std::stringstream header(line);
  for (std::string c; std::getline(header, c, ',');) columns.push_back(c);
  std::map<double, std::map<std::string, double>> curve;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::map<std::string, double> values;
    std::string cell;
    for (const std::string& c : columns) {
      std::getline(row, cell, ',');
      values[c] = std::stod(cell);
    }
    curve[values.at("threshold")] = values;
  }
  return curve;
}

TEST_F(EvalThresholdCurve, PrCurveIsThePrecisionAndRecallOfThePredictionsAtEachThreshold) {
  const test::CliResult r =
      eval("--logit-threshold 0.7 --json " + path("r.json") + " --save-predictions " +
           path("p.h5") + " --pr-curve " + path("c.csv") + " --pr-curve-png " + path("c.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Logit threshold t:"), std::string::npos) << r.output;
  const auto curve = read_curve(path("c.csv"));
  ASSERT_EQ(curve.size(), 18u);  // -4 … 4 by 0.5, and 0.7
  EXPECT_EQ(curve.begin()->first, -4);
  EXPECT_EQ(curve.rbegin()->first, 4);
  ASSERT_TRUE(curve.count(0.7));
  const std::vector<SeenPair> pairs = seen_pairs(path("p.h5"));
  for (const double t : {-2.0, 0.0, 0.7, 1.5}) {
    double precision = 0, recall = 0, f = 0, matches = 0;
    for (const SeenPair& p : pairs) {
      double tp = 0, predicted = 0, actual = 0;
      for (std::size_t i = 0; i < p.logits.size(); ++i) {
        const bool pred = p.logits[i] > t, truth = p.sample.ys[i] < 1e-4f;
        tp += pred && truth;
        predicted += pred;
        actual += truth;
        matches += p.logits[i] >= t;
      }
      const double P = predicted > 0 ? tp / predicted : 0, R = actual > 0 ? tp / actual : 0;
      precision += P / kPairs;
      recall += R / kPairs;
      f += 2 * P * R / (P + R + 1e-15) / kPairs;
    }
    const std::map<std::string, double>& row = curve.at(t);
    EXPECT_NEAR(row.at("precision"), precision, 1e-12) << "t = " << t;
    EXPECT_NEAR(row.at("recall"), recall, 1e-12) << "t = " << t;
    EXPECT_NEAR(row.at("f_score"), f, 1e-12) << "t = " << t;
    EXPECT_NEAR(row.at("ransac_matches"), matches / kPairs, 1e-9) << "t = " << t;
  }
  EXPECT_GT(curve.at(-4).at("recall"), curve.at(4).at("recall"));  // the logits spread
  double last_recall = 2, last_matches = 1e300;
  for (const auto& [t, row] : curve) {
    EXPECT_LE(row.at("recall"), last_recall) << "t = " << t;
    EXPECT_LE(row.at("ransac_matches"), last_matches) << "t = " << t;
    EXPECT_LE(row.at("ratio_ransac_matches"), row.at("ransac_matches")) << "t = " << t;
    last_recall = row.at("recall");
    last_matches = row.at("ransac_matches");
  }
  // The point at the evaluation's T is its RANSAC rows.
  const nlohmann::json report = read_json(path("r.json"));
  for (const char* m : {"map5", "map10", "map20"}) {
    EXPECT_NEAR(curve.at(0.7).at(std::string("ransac_") + m),
                method(report, "OANet + RANSAC").at(m).get<double>(), 1e-9);
    EXPECT_NEAR(curve.at(0.7).at(std::string("ratio_ransac_") + m),
                method(report, "OANet ∩ ratio + RANSAC").at(m).get<double>(), 1e-9);
  }
  EXPECT_EQ(test::file_bytes(path("c.png")).substr(0, 8), "\x89PNG\r\n\x1a\n");
}

TEST_F(EvalThresholdCurve, ABadThresholdOrACurveWithoutANetworkIsAUsageErrorNamingTheFlag) {
  for (const std::string value : {"nan", "inf", "-inf", "abc", "1.5x", "''"}) {
    const test::CliResult r = eval("--logit-threshold " + value + " --pr-curve " + path("c.csv"));
    EXPECT_EQ(r.exit_code, 2) << value << ": " << r.output;
    EXPECT_NE(r.output.find("--logit-threshold"), std::string::npos) << value << ": " << r.output;
    EXPECT_FALSE(fs::exists(path("c.csv"))) << value;
  }
  const test::CliResult baseline = test::run_cli("eval " + path("data.h5") + " --baseline-only "
                                                 "--pr-curve " + path("c.csv"));
  EXPECT_EQ(baseline.exit_code, 2) << baseline.output;
  EXPECT_NE(baseline.output.find("--baseline-only runs no network"), std::string::npos)
      << baseline.output;
  EXPECT_FALSE(fs::exists(path("c.csv")));
}

}  // namespace
}  // namespace oanet
