#include "tools/cli/match_pairs.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "host/core/atomic_file.h"
#include "host/core/error.h"
#include "host/data/real_pair_dump.h"
#include "host/eval/eval_report.h"
#include "host/match/match_evaluation.h"
#include "host/match/match_report.h"
#include "tools/cli/exit_codes.h"
#include "tools/cli/progress.h"

namespace oanet::cli {
namespace {

namespace fs = std::filesystem;

std::string where(const PairsRun& run, const PairEntry& e) {
  return run.pairs_file + ", line " + std::to_string(e.line);
}

// "line12_0000_0001.json": the line keeps names unique, the stems make it readable.
std::string report_name(const PairEntry& e) {
  return "line" + std::to_string(e.line) + "_" + fs::path(e.image0).stem().string() + "_" +
         fs::path(e.image1).stem().string() + ".json";
}

double degrees(double radians) { return radians * 180 / std::numbers::pi; }

nlohmann::json pose_errors(const PairResult& r) {
  auto one = [](const PoseError& e) {
    return nlohmann::json{{"rotation_deg", degrees(e.rotation)},
                          {"translation_deg", degrees(e.translation)}};
  };
  return {{kMethodNetwork, one(r.network)},
          {kMethodNetworkRansac, one(r.network_ransac)},
          {kMethodRansac, one(r.ransac)}};
}

struct PairOutcome {
  nlohmann::json summary;
  bool skipped = false;
};

PairOutcome match_entry(const PairsRun& run, const std::string& images, const PairEntry& e,
                        MatchModel& model, const MatchSettings& settings, Evaluator& evaluator,
                        std::int64_t& evaluated) {
  const std::string path0 = (fs::path(images) / e.image0).string();
  const std::string path1 = (fs::path(images) / e.image1).string();
  PairOutcome out;
  out.summary = {{"line", e.line}, {"image0", e.image0}, {"image1", e.image1}};
  cv::Mat image0, image1;
  try {
    image0 = load_image(path0);
    image1 = load_image(path1);
  } catch (const Error& error) {
    throw Error(where(run, e) + ": " + error.what());
  }
  const std::optional<CameraPair> cameras =
      e.has_intrinsics ? std::optional(CameraPair{e.K0, e.K1}) : std::nullopt;
  MatchResult result;
  try {
    result = match_images(*model.backend, image0, image1, cameras, settings, path0, path1);
  } catch (const TooFewMatches& error) {
    out.skipped = true;
    out.summary["skipped"] = std::string(error.what());
    std::fprintf(stderr, "skipped %s: %s\n", where(run, e).c_str(), error.what());
    return out;
  } catch (const Error& error) {
    throw Error(where(run, e) + ": " + error.what());
  }
  MatchContext context;
  context.image0 = path0, context.image1 = path1;
  context.size0 = image0.size(), context.size1 = image1.size();
  context.cameras = cameras;
  context.checkpoint = model.checkpoint, context.device = model.device;
  context.settings = settings;
  const std::string name = report_name(e);
  write_match_report(result, context, (fs::path(run.out) / name).string());
  out.summary["json"] = name;
  out.summary["matches"] = result.used.size();
  out.summary["inliers"] = result.inliers();
  const double baseline = std::sqrt(e.t[0] * e.t[0] + e.t[1] * e.t[1] + e.t[2] * e.t[2]);
  if (e.has_pose && baseline > kMinBaseline) {
    const PairResult& r =
        evaluator.add(ground_truth_sample(result, e.R, e.t, evaluated++), prediction_of(result));
    out.summary["pose_error"] = pose_errors(r);
  } else if (e.has_pose) {
    out.summary["not_evaluated"] = "the ground-truth translation is zero (no epipolar geometry)";
  }
  return out;
}

}  // namespace

int match_pairs(const PairsRun& run, const std::vector<PairEntry>& pairs, MatchModel& model,
                const MatchSettings& settings) {
  const std::string images =
      run.images.empty() ? (fs::path(run.pairs_file).parent_path() / "images").string()
                         : run.images;
  std::error_code error;
  fs::create_directories(run.out, error);
  OANET_CHECK(!error && fs::is_directory(run.out), "--out '", run.out,
              "' cannot be created: ", error.message());
  Evaluator evaluator(run.pairs_file);
  std::int64_t evaluated = 0, skipped = 0;
  nlohmann::json summary = {{"pairs_file", run.pairs_file}, {"images", images},
                            {"checkpoint", model.checkpoint}, {"device", model.device}};
  summary["pairs"] = nlohmann::json::array();
  ProgressBar bar("match", static_cast<std::int64_t>(pairs.size()), "pairs");
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    PairOutcome o = match_entry(run, images, pairs[i], model, settings, evaluator, evaluated);
    skipped += o.skipped;
    summary["pairs"].push_back(std::move(o.summary));
    bar.update(static_cast<std::int64_t>(i + 1));
  }
  bar.finish();
  summary["matched"] = static_cast<std::int64_t>(pairs.size()) - skipped;
  summary["skipped"] = skipped;
  std::printf("matched %lld of %zu pairs (%lld skipped: too few matches), one JSON each in %s\n",
              static_cast<long long>(pairs.size() - static_cast<std::size_t>(skipped)),
              pairs.size(), static_cast<long long>(skipped), run.out.c_str());
  if (evaluated > 0) {
    EvalReport report = evaluator.report();
    report.checkpoint = model.checkpoint;
    std::fputs(format_eval_table(report).c_str(), stdout);
    const std::string eval_path = (fs::path(run.out) / "eval_report.json").string();
    write_eval_report_json(report, eval_path);
    summary["eval_report"] = "eval_report.json";
    summary["evaluated"] = evaluated;
    if (skipped > 0)
      std::printf("(the %lld skipped pairs are not in the table)\n",
                  static_cast<long long>(skipped));
  }
  const std::string summary_path = (fs::path(run.out) / "summary.json").string();
  write_file_atomically(summary_path, summary.dump(1) + "\n");
  std::printf("wrote %s\n", summary_path.c_str());
  return kExitOk;
}

}  // namespace oanet::cli
