// `oanet eval` of one checkpoint on a real dump (the Herz-Jesu set of ../shared/data, 28 pairs of
// ~2000 SIFT matches) gives the same mAP with --precision fast and --precision exact, and with
// --precision half (float16 maps, where the device supports it) and fast with the shipped model,
// within one pair: every cumulative accuracy (below 5°, 10°, … 30°) of the network without and
// with RANSAC differs by at most 1/pairs. One pair may flip: the modes round differently, and a
// pair whose pose error sits at a threshold, or whose RANSAC sees one more or one fewer point with
// logit ≥ 0, can land on the other side. The fast/exact checkpoint comes from a short CPU training
// run on synthetic data. Skipped without ../shared, without the oanet binary or without a Vulkan
// device.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "tests/support/cli_run.h"
#include "tests/support/compare.h"
#include "tests/support/shipped_models.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::run_cli;

constexpr int kNoVulkanDevice = 4;  // oanet's exit code (tools/cli/exit_codes.h)
constexpr int kUsage = 2;           // … and a mode the device cannot run

// A model trained for a few dozen steps on synthetic pairs, on the CPU: the demo's width
// (C 32, K 16, depth 12), enough for logits that separate inliers, so that the mask and the
// network's E depend on the values the two modes compute.
std::string train_checkpoint(const std::string& dir) {
  const std::string train = dir + "/train.h5", val = dir + "/val.h5", run = dir + "/run";
  const std::string synth = " --points 128 --min-points 96";
  EXPECT_EQ(run_cli("synth " + train + " --pairs 96 --seed 1" + synth).exit_code, 0);
  EXPECT_EQ(run_cli("synth " + val + " --pairs 4 --seed 2" + synth).exit_code, 0);
  const test::CliResult r =
      run_cli("train --device cpu --data " + train + " --val " + val + " --out " + run +
              " --net_channels 32 --clusters 16 --train_batch_size 8 --train_lr 3e-3"
              " --train_iter 40 --val_intv 40 --save_intv 40 --loss_essential_init_iter 10");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return run + "/checkpoint_last.h5";
}

// The JSON report of `oanet eval` on |data| in |precision| mode; null when there is no Vulkan
// device or it cannot run |precision| (the comparison skips), and the test fails on any other
// error.
nlohmann::json eval_report(const std::string& data, const std::string& checkpoint,
                           const std::string& precision, const std::string& json) {
  const test::CliResult r =
      run_cli("eval " + data + " --checkpoint " + checkpoint + " --device vulkan --precision " +
              precision + " --json " + json);
  if (r.exit_code == kNoVulkanDevice) return nullptr;
  if (r.exit_code == kUsage && precision == "half" &&
      r.output.find("precision half needs") != std::string::npos)
    return nullptr;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("precision " + precision), std::string::npos) << r.output;
  return nlohmann::json::parse(std::ifstream(json), nullptr, false);
}

const nlohmann::json& method(const nlohmann::json& report, const std::string& name) {
  for (const nlohmann::json& m : report.at("methods"))
    if (m.at("name") == name) return m;
  throw std::runtime_error("no method '" + name + "' in the report");
}

void print_maps(const char* mode, const nlohmann::json& m) {
  std::printf("[ herzjesu ] %-5s %-15s mAP@5 %6.2f  mAP@10 %6.2f  mAP@20 %6.2f\n", mode,
              m.at("name").get<std::string>().c_str(), 100 * m.at("map5").get<double>(),
              100 * m.at("map10").get<double>(), 100 * m.at("map20").get<double>());
}

// Every cumulative accuracy of the network, without and with RANSAC, of report |a| (mode |a_mode|)
// within one pair of report |b|'s; both printed.
void expect_within_one_pair(const nlohmann::json& a, const nlohmann::json& b, const char* a_mode,
                            const char* b_mode) {
  const double one_pair = 1.0 / a.at("pairs").get<int>();
  for (const std::string name : {"OANet", "OANet + RANSAC"}) {
    const nlohmann::json &ma = method(a, name), &mb = method(b, name);
    print_maps(a_mode, ma);
    print_maps(b_mode, mb);
    for (const auto& [edge, accuracy] : ma.at("accuracy_below_deg").items()) {
      const double in_a = accuracy.get<double>();
      const double in_b = mb.at("accuracy_below_deg").at(edge).get<double>();
      EXPECT_LE(std::abs(in_a - in_b), one_pair + 1e-9)  // the JSON has 10 digits
          << name << ", accuracy below " << edge << "°: " << a_mode << " " << in_a << ", " << b_mode
          << " " << in_b;
    }
  }
}

TEST(EvalPrecisionModesShared, HerzJesuMapAgreesWithinOnePair) {
  const std::string folder = test::shared_path("data/herzjesu_p8");
  if (folder.empty()) GTEST_SKIP() << "../shared/data not present";
  if (!std::filesystem::exists(OANET_CLI_PATH)) GTEST_SKIP() << "oanet binary not built";
  test::TempPath dir("");
  std::filesystem::create_directories(dir.str());
  const std::string data = dir.str() + "/herzjesu.h5";
  const test::CliResult dump = run_cli("dump " + folder + "/pairs_with_gt.txt " + data);
  ASSERT_EQ(dump.exit_code, 0) << dump.output;
  const std::string checkpoint = train_checkpoint(dir.str());
  ASSERT_TRUE(std::filesystem::exists(checkpoint)) << checkpoint;

  const nlohmann::json fast = eval_report(data, checkpoint, "fast", dir.str() + "/fast.json");
  if (fast.is_null()) GTEST_SKIP() << "no Vulkan device";
  const nlohmann::json exact = eval_report(data, checkpoint, "exact", dir.str() + "/exact.json");
  ASSERT_TRUE(fast.is_object() && exact.is_object()) << "a report is no JSON object";
  const int pairs = fast.at("pairs").get<int>();
  ASSERT_EQ(pairs, 28);  // every Herz-Jesu pair is dumped (none has a zero baseline)
  ASSERT_EQ(exact.at("pairs").get<int>(), pairs);

  expect_within_one_pair(fast, exact, "fast", "exact");
  // Not a vacuous agreement: the trained model with RANSAC recovers some poses within 20°.
  EXPECT_GT(method(fast, "OANet + RANSAC").at("map20").get<double>(), 0.0) << fast.dump();

  // Half mode against fast with the shipped model, the one users run: the synthetic checkpoint's
  // logits crowd around 0, where float16 maps flip which points RANSAC sees (2 pairs differ at
  // 20–30° there; docs/numerics.md).
  const std::string shipped = test::default_model_path();
  const nlohmann::json half = eval_report(data, shipped, "half", dir.str() + "/half.json");
  if (half.is_null()) {
    std::printf("[ herzjesu ] half: not run, the device lacks float16 maps\n");
    return;
  }
  const nlohmann::json shipped_fast =
      eval_report(data, shipped, "fast", dir.str() + "/shipped_fast.json");
  ASSERT_TRUE(half.is_object() && shipped_fast.is_object()) << "a report is no JSON object";
  ASSERT_EQ(half.at("pairs").get<int>(), pairs);
  expect_within_one_pair(half, shipped_fast, "half", "fast");
  EXPECT_GT(method(half, "OANet + RANSAC").at("map20").get<double>(), 0.5) << half.dump();
}

}  // namespace
}  // namespace oanet
