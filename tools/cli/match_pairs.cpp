#include "tools/cli/match_pairs.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <thread>

#include "base/atomic_file.h"
#include "base/error.h"
#include "host/core/distinct_outputs.h"
#include "host/data/real_pair_dump.h"
#include "host/eval/eval_report.h"
#include "host/match/collection_matching.h"
#include "host/match/match_evaluation.h"
#include "host/match/match_report.h"
#include "host/match/pair_lists.h"
#include "layers/vulkan_backend.h"
#include "tools/cli/exit_codes.h"
#include "tools/cli/progress.h"

namespace oanet::cli {
namespace {

namespace fs = std::filesystem;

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

std::string images_folder(const PairsRun& run) {
  if (!run.images.empty()) return run.images;
  return (fs::path(run.pairs_file).parent_path() / "images").string();
}

std::string where(const PairsRun& run, const PairEntry& e) {
  if (run.pairs_file.empty()) return run.images + ", pair " + std::to_string(e.line);
  return run.pairs_file + ", line " + std::to_string(e.line);
}

// The files a run writes into --out, and the files it reads that could be among them.
std::vector<NamedPath> outputs_of(const PairsRun& run, const std::vector<PairEntry>& pairs) {
  std::vector<NamedPath> out = {
      {"--out's summary", (fs::path(run.out) / "summary.json").string()},
      {"--out's evaluation", (fs::path(run.out) / "eval_report.json").string()}};
  for (const PairEntry& e : pairs)
    out.emplace_back("the report of " + where(run, e),
                     (fs::path(run.out) / report_name(e)).string());
  return out;
}

std::vector<NamedPath> inputs_of(const PairsRun& run, const MatchModels& models) {
  std::vector<NamedPath> in = {{"--pairs", run.pairs_file}, {"the checkpoint", models.primary}};
  if (models.fundamental) in.emplace_back("the fundamental-mode checkpoint", *models.fundamental);
  return in;
}

bool known(KSource s) { return s == KSource::kGiven || s == KSource::kExif; }

// Writes each pair's report as it is delivered, and gathers the summary and the evaluation.
class PairReports {
 public:
  PairReports(const PairsRun& run, const std::vector<PairEntry>& pairs, const MatchModels& models,
              const std::vector<backends::LoadedModel>& opened, const MatchSettings& settings)
      : run_(run),
        pairs_(pairs),
        models_(models),
        opened_(opened),
        settings_(settings),
        evaluator_(run.pairs_file.empty() ? run.images : run.pairs_file),
        bar_("match", static_cast<std::int64_t>(pairs.size()), "pairs") {
    summary_["pairs"] = nlohmann::json::array();
  }

  void add(PairOutcome&& o) {
    const PairEntry& e = pairs_[o.index];
    nlohmann::json s = {{"line", e.line}, {"image0", e.image0}, {"image1", e.image1}};
    const std::string path0 = (fs::path(images_folder(run_)) / e.image0).string();
    const std::string path1 = (fs::path(images_folder(run_)) / e.image1).string();
    warn_once(path0, o.k0);
    warn_once(path1, o.k1);
    if (!o.result) {
      ++skipped_;
      s["skipped"] = o.skipped;
      std::fprintf(stderr, "skipped %s: %s\n", where(run_, e).c_str(), o.skipped.c_str());
    } else {
      const MatchResult& result = *o.result;
      const backends::LoadedModel& model = opened_[o.model];
      MatchSettings settings = settings_;
      settings.filters = model.filters;
      MatchContext context;
      context.image0 = path0, context.image1 = path1;
      context.size0 = o.size0, context.size1 = o.size1;
      context.cameras = o.cameras;
      context.checkpoint = model.checkpoint, context.device = model.device;
      context.settings = settings;
      context.source0 = o.k0.source, context.source1 = o.k1.source;
      context.detail0 = o.k0.detail, context.detail1 = o.k1.detail;
      context.model_choice =
          model_choice_reason(models_, model.checkpoint, known(o.k0.source) && known(o.k1.source));
      const std::string name = report_name(e);
      write_match_report(result, context, (fs::path(run_.out) / name).string());
      s["json"] = name;
      s["matches"] = result.used.size();
      s["inliers"] = result.inliers();
      s["mode"] = result.fundamental ? "fundamental" : "essential";
      const double baseline = std::sqrt(e.t[0] * e.t[0] + e.t[1] * e.t[1] + e.t[2] * e.t[2]);
      if (e.has_pose && baseline > kMinBaseline) {
        const PairResult& r = evaluator_.add(ground_truth_sample(result, e.R, e.t, evaluated_++),
                                             prediction_of(result));
        s["pose_error"] = pose_errors(r);
      } else if (e.has_pose) {
        s["not_evaluated"] = "the ground-truth translation is zero (no epipolar geometry)";
      }
    }
    summary_["pairs"].push_back(std::move(s));
    bar_.update(static_cast<std::int64_t>(summary_["pairs"].size()));
  }

  int finish(const CollectionStats& stats, int batch) {
    bar_.finish();
    const auto n = static_cast<std::int64_t>(pairs_.size());
    summary_["pairs_file"] = run_.pairs_file;
    summary_["images"] = images_folder(run_);
    summary_["checkpoint"] = opened_[0].checkpoint;
    if (opened_.size() > 1) summary_["fundamental_checkpoint"] = opened_[1].checkpoint;
    summary_["device"] = opened_[0].device;
    summary_["matched"] = n - skipped_;
    summary_["skipped"] = skipped_;
    std::printf("matched %lld of %lld pairs (%lld skipped: too few matches), one JSON each in %s\n",
                static_cast<long long>(n - skipped_), static_cast<long long>(n),
                static_cast<long long>(skipped_), run_.out.c_str());
    add_statistics(stats, batch);
    if (evaluated_ > 0) {
      EvalReport report = evaluator_.report();
      report.checkpoint = opened_[0].checkpoint;
      std::fputs(format_eval_table(report).c_str(), stdout);
      write_eval_report_json(report, (fs::path(run_.out) / "eval_report.json").string());
      summary_["eval_report"] = "eval_report.json";
      summary_["evaluated"] = evaluated_;
      if (skipped_ > 0)
        std::printf("(the %lld skipped pairs are not in the table)\n",
                    static_cast<long long>(skipped_));
    }
    const std::string summary_path = (fs::path(run_.out) / "summary.json").string();
    write_file_atomically(summary_path, summary_.dump(1) + "\n");
    std::printf("wrote %s\n", summary_path.c_str());
    return kExitOk;
  }

 private:
  void warn_once(const std::string& path, const ImageIntrinsics& k) {
    if (k.warning.empty() || !warned_.insert(path).second) return;
    std::fprintf(stderr, "oanet match: warning: %s: %s; K from %s instead\n", path.c_str(),
                 k.warning.c_str(),
                 k.source == KSource::kPrior ? "the prior f = 1.2 max(w, h)" : "none (F alone)");
  }

  // Extractions per image (each once, unless the cache was too small) and time per stage.
  void add_statistics(const CollectionStats& stats, int batch) {
    std::int64_t extractions = 0;
    nlohmann::json per_image = nlohmann::json::object();
    for (const auto& [path, count] : stats.cache.extractions) {
      per_image[path] = count;
      extractions += count;
    }
    const double s = 1e-3;
    summary_["extractions"] = {{"images", stats.cache.extractions.size()},
                               {"total", extractions},
                               {"per_image", per_image},
                               {"dropped_from_cache", stats.cache.dropped},
                               {"cache_peak_mib", static_cast<double>(stats.cache.peak_bytes) /
                                                      (1 << 20)}};
    summary_["batch"] = batch;
    summary_["threads"] = stats.threads;
    summary_["batches"] = stats.batches;
    summary_["timings_s"] = {{"wall", stats.wall_ms * s},
                             {"extraction", stats.cache.extraction_ms * s},
                             {"matching", stats.matching_ms * s},
                             {"network", stats.network_ms * s},
                             {"geometry", stats.geometry_ms * s},
                             {"output", stats.output_ms * s}};
    summary_["pairs_per_s"] = static_cast<double>(pairs_.size()) / (stats.wall_ms * s);
    std::printf("features: %zu images, %lld extractions (%s), cache peak %.0f of %d MiB\n",
                stats.cache.extractions.size(), static_cast<long long>(extractions),
                extractions == static_cast<std::int64_t>(stats.cache.extractions.size())
                    ? "each image once"
                    : "more than once: raise --cache-mib",
                static_cast<double>(stats.cache.peak_bytes) / (1 << 20), run_.cache_mib);
    std::printf("time: %.1f s, %.2f pairs/s; extraction %.1f s and matching %.1f s on %d "
                "threads, network %.1f s in %lld batches of up to %d, geometry %.1f s, output "
                "%.1f s\n",
                stats.wall_ms * s, summary_["pairs_per_s"].get<double>(),
                stats.cache.extraction_ms * s, stats.matching_ms * s, stats.threads,
                stats.network_ms * s, static_cast<long long>(stats.batches), batch,
                stats.geometry_ms * s, stats.output_ms * s);
  }

  const PairsRun& run_;
  const std::vector<PairEntry>& pairs_;
  const MatchModels& models_;
  const std::vector<backends::LoadedModel>& opened_;
  const MatchSettings& settings_;
  Evaluator evaluator_;
  ProgressBar bar_;
  nlohmann::json summary_;
  std::set<std::string> warned_;
  std::int64_t evaluated_ = 0, skipped_ = 0;
};

}  // namespace

std::vector<PairEntry> pairs_of(const PairsRun& run) {
  if (!run.pairs_file.empty()) return read_pairs_file_without_ground_truth(run.pairs_file);
  const std::vector<std::string> names = list_images(run.images);
  return run.exhaustive ? exhaustive_pairs(names) : sequential_pairs(names, run.sequential);
}

int default_batch(ModelBackend& backend) {
  auto* vulkan = dynamic_cast<layers::VulkanBackend*>(&backend);
  if (!vulkan) return 1;
  return vulkan->context().device().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 8 : 32;
}

int match_pairs(const PairsRun& run, const std::vector<PairEntry>& pairs, const MatchModels& models,
                const std::function<backends::LoadedModel(const std::string&)>& open,
                const MatchSettings& settings) {
  std::error_code error;
  fs::create_directories(run.out, error);
  OANET_CHECK(!error && fs::is_directory(run.out), "--out '", run.out,
              "' cannot be created: ", error.message());
  check_outputs_are_not_inputs(outputs_of(run, pairs), inputs_of(run, models));
  std::vector<backends::LoadedModel> opened;
  opened.push_back(open(models.primary));
  // The fundamental-mode model runs the pairs whose line gives no K and whose EXIF has none.
  const bool some_without_k =
      std::any_of(pairs.begin(), pairs.end(), [](const PairEntry& e) { return !e.has_intrinsics; });
  if (models.fundamental && some_without_k) opened.push_back(open(*models.fundamental));

  std::vector<CollectionPair> list;
  const std::string images = images_folder(run);
  for (const PairEntry& e : pairs) {
    CollectionPair p;
    p.path0 = (fs::path(images) / e.image0).string();
    p.path1 = (fs::path(images) / e.image1).string();
    if (e.has_intrinsics) p.given = CameraPair{e.K0, e.K1};
    p.where = where(run, e);
    list.push_back(std::move(p));
  }
  std::vector<CollectionModel> collection_models;
  for (backends::LoadedModel& m : opened) collection_models.push_back({m.backend.get(), m.filters});
  CollectionOptions options;
  options.settings = settings;
  options.threads = run.threads > 0
                        ? run.threads
                        : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  options.batch = run.batch > 0 ? run.batch : default_batch(*opened[0].backend);
  options.cache_bytes = static_cast<std::size_t>(run.cache_mib) << 20;

  PairReports reports(run, pairs, models, opened, settings);
  const CollectionStats stats =
      match_collection(list, collection_models, options,
                       [&](PairOutcome&& o) { reports.add(std::move(o)); });
  return reports.finish(stats, options.batch);
}

}  // namespace oanet::cli
