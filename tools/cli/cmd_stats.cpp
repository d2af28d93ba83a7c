// oanet stats DATA.h5...: the statistics that compare synthetic with real matches
// (host/data/dump_statistics.h), as a Markdown table with one column per file.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/core/config.h"
#include "host/data/dataset.h"
#include "host/data/dump_statistics.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {
namespace {

// What `oanet stats` is configured by; the initializers are the defaults.
struct StatsOptions {
  std::vector<std::string> data;
  LossConfig loss;   // obj_geod_th only: the inlier label
  DataOptions test;  // ratio_threshold only: the ratio test
  std::int64_t max_pairs = 0;
  bool json = false;
};

nlohmann::json to_json(const Quantiles& q) {
  const auto value = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
  return {{"p10", value(q.p10)}, {"p50", value(q.p50)}, {"p90", value(q.p90)}};
}

nlohmann::json to_json(const DumpStatistics& s, const std::string& path) {
  const auto value = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
  return {{"file", path},
          {"pairs", s.pairs},
          {"points", to_json(s.points)},
          {"outlier_ratio", to_json(s.outlier_ratio)},
          {"outlier_ratio_after_ratio_test", to_json(s.outlier_ratio_after_ratio_test)},
          {"ratio_inliers", to_json(s.ratio_inliers)},
          {"ratio_outliers", to_json(s.ratio_outliers)},
          {"inliers_passing_ratio_test", value(s.inliers_passing_ratio_test)},
          {"outliers_passing_ratio_test", value(s.outliers_passing_ratio_test)},
          {"mutual_inliers", value(s.mutual_inliers)},
          {"mutual_outliers", value(s.mutual_outliers)},
          {"inlier_epipolar_px", to_json(s.inlier_epipolar_px)},
          {"inlier_sampson_px", to_json(s.inlier_sampson_px)},
          {"inlier_sampson_px_ratio_test", to_json(s.inlier_sampson_px_ratio_test)},
          {"rotation_deg", to_json(s.rotation_deg)},
          {"forward_motion", to_json(s.forward_motion)},
          {"fov_deg", to_json(s.fov_deg)},
          {"depth_over_baseline", to_json(s.depth_over_baseline)},
          {"depth_spread", to_json(s.depth_spread)}};
}

std::string number(double v, double scale, int decimals) {
  if (!std::isfinite(v)) return "–";
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, v * scale);
  return text;
}

std::string triple(const Quantiles& q, double scale = 1, int decimals = 0) {
  return number(q.p10, scale, decimals) + " / " + number(q.p50, scale, decimals) + " / " +
         number(q.p90, scale, decimals);
}

struct Row {
  const char* name;
  std::string (*value)(const DumpStatistics&);
};

const std::vector<Row> kRows = {
    {"pairs", [](const DumpStatistics& s) { return std::to_string(s.pairs); }},
    {"correspondences per pair", [](const DumpStatistics& s) { return triple(s.points); }},
    {"outlier ratio per pair, %",
     [](const DumpStatistics& s) { return triple(s.outlier_ratio, 100); }},
    {"outlier ratio after the ratio test, %",
     [](const DumpStatistics& s) { return triple(s.outlier_ratio_after_ratio_test, 100); }},
    {"ratio of inliers", [](const DumpStatistics& s) { return triple(s.ratio_inliers, 1, 2); }},
    {"ratio of outliers", [](const DumpStatistics& s) { return triple(s.ratio_outliers, 1, 2); }},
    {"inliers / outliers passing the ratio test, %",
     [](const DumpStatistics& s) {
       return number(s.inliers_passing_ratio_test, 100, 0) + " / " +
              number(s.outliers_passing_ratio_test, 100, 0);
     }},
    {"inliers / outliers mutual, %",
     [](const DumpStatistics& s) {
       return number(s.mutual_inliers, 100, 0) + " / " + number(s.mutual_outliers, 100, 0);
     }},
    {"inlier symmetric epipolar distance, px",
     [](const DumpStatistics& s) { return triple(s.inlier_epipolar_px, 1, 2); }},
    {"inlier Sampson distance, px",
     [](const DumpStatistics& s) { return triple(s.inlier_sampson_px, 1, 2); }},
    {"inlier Sampson distance after the ratio test, px",
     [](const DumpStatistics& s) { return triple(s.inlier_sampson_px_ratio_test, 1, 2); }},
    {"rotation, degrees", [](const DumpStatistics& s) { return triple(s.rotation_deg); }},
    {"forward share of the motion",
     [](const DumpStatistics& s) { return triple(s.forward_motion, 1, 2); }},
    {"field of view (longer side), degrees",
     [](const DumpStatistics& s) { return triple(s.fov_deg); }},
    {"median inlier depth / baseline",
     [](const DumpStatistics& s) { return triple(s.depth_over_baseline, 1, 1); }},
    {"inlier depth spread (p90 / p10)",
     [](const DumpStatistics& s) { return triple(s.depth_spread, 1, 2); }},
};

}  // namespace

int cmd_stats(const Args& args) {
  CLI::App app(
      "Print the statistics of dump files that matter for training (docs/data.md, "
      "'Synthetic against real'), one column per file, as a Markdown table: per-pair "
      "outlier ratio (label: ys >= --obj_geod_th), ratio and mutual of inliers and "
      "outliers, the inliers' epipolar distances in pixels, the pairs' rotation, motion, "
      "field of view and depth against baseline. Triples are the 10th / 50th / 90th "
      "percentiles.",
      "oanet stats");
  configure_command(app);
  StatsOptions o;
  app.add_option("DATA", o.data, "dump files (.h5)")->required();
  add_inlier_threshold_option(app, o.loss);
  add_option(app, "max-pairs", o.max_pairs, "only the first N pairs of each file (0: all)")
      ->check(CLI::NonNegativeNumber);
  add_flag(app, "json", o.json, "print a JSON array, one object per file, instead of the table");
  if (!parse_command_line(app, args)) return kExitOk;
  std::vector<DumpStatistics> stats;
  for (const std::string& path : o.data)
    stats.push_back(dump_statistics(path, o.loss.obj_geod_th, o.test.ratio_threshold, o.max_pairs));
  if (o.json) {
    nlohmann::json files = nlohmann::json::array();
    for (std::size_t i = 0; i < stats.size(); ++i) files.push_back(to_json(stats[i], o.data[i]));
    std::printf("%s\n", files.dump(1).c_str());
    return kExitOk;
  }
  std::printf("| statistic |");
  for (const std::string& path : o.data) std::printf(" %s |", path.c_str());
  std::printf("\n|---|");
  for (std::size_t i = 0; i < o.data.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (const Row& row : kRows) {
    std::printf("| %s |", row.name);
    for (const DumpStatistics& s : stats) std::printf(" %s |", row.value(s).c_str());
    std::printf("\n");
  }
  return kExitOk;
}

}  // namespace oanet::cli
