// oanet colmap-verify --database DB: OANet as COLMAP's geometric verification. Every matched pair
// of the feature database through the network, the result in `two_view_geometries`, one
// transaction (host/colmap/database_verification.h); `colmap mapper` then reconstructs from it.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "backends/model_loading.h"
#include "base/error.h"
#include "host/colmap/database_verification.h"
#include "host/match/match_filters.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {
namespace {

// What `oanet colmap-verify` is configured by; the initializers are the defaults.
struct ColmapVerifyCommand {
  std::string database, image_path, checkpoint;
  backends::DeviceChoice device;
  int use_ratio = kFromCheckpoint, use_mutual = kFromCheckpoint;
  VerifyOptions verify;
};

void declare_options(CLI::App& app, ColmapVerifyCommand& o) {
  add_option(app, "database", o.database,
             "COLMAP 3.8 feature database (colmap feature_extractor "
             "and a matcher wrote its keypoints, descriptors and matches)")
      ->required();
  add_option(app, "image_path", o.image_path,
             "the images' folder, as given to COLMAP: when "
             "given, every image of a pair must be there (the database's names are relative to "
             "it)");
  add_option(app, "checkpoint", o.checkpoint, "model checkpoint (.h5; default: the shipped model)");
  add_side_channel_options(app, o.use_ratio, o.use_mutual);
  add_device_option(app, o.device);
  add_flag(app, "ransac", o.verify.settings.ransac,
           "E by RANSAC on the network's inliers "
           "(logit >= 0), and as inliers every match within --max-error of it, instead of the "
           "network's inliers and E");
  add_option(app, "max-error", o.verify.max_error,
             "--ransac: the inliers' distance to RANSAC's "
             "E in pixels (Sampson; COLMAP's SiftMatching.max_error)")
      ->check(finite_number(0, true));
  add_flag(app, "overwrite", o.verify.overwrite,
           "replace the rows of pairs that already have "
           "one (by default they are kept and those pairs are not verified again)");
  add_option(app, "min-inliers", o.verify.min_inliers,
             "pairs with fewer inliers are written "
             "unverified (COLMAP's min_num_inliers)")
      ->check(at_least(0));
  add_option(app, "batch", o.verify.batch,
             "pairs of equal match counts run in one forward, at "
             "most")
      ->check(at_least(1));
}

// Every image of |pairs| under |folder|: a database is not verified against other photos.
void check_images(const ColmapDatabase& db, const std::string& folder) {
  OANET_CHECK(std::filesystem::is_directory(folder), "--image_path '", folder, "' is not a folder");
  for (const MatchedPair& p : db.matched_pairs())
    for (const std::int64_t id : {p.image_id1, p.image_id2}) {
      const std::string& name = db.image(id).name;
      OANET_CHECK(std::filesystem::is_regular_file(std::filesystem::path(folder) / name),
                  "database '", db.path(), "': image '", name, "' (image_id ", id,
                  ") is not in --image_path '", folder,
                  "': give the folder the database was made from");
    }
}

void print_summary(const VerifySummary& s, const std::string& database) {
  std::printf(
      "%s: %lld matched pairs: %lld verified (%lld CALIBRATED, %lld UNCALIBRATED), %lld "
      "unverified (too few matches or inliers), %lld kept (they had a row; --overwrite "
      "replaces them)\n",
      database.c_str(), static_cast<long long>(s.pairs), static_cast<long long>(s.verified),
      static_cast<long long>(s.calibrated), static_cast<long long>(s.verified - s.calibrated),
      static_cast<long long>(s.unverified), static_cast<long long>(s.kept));
  std::printf("inliers: %lld of the %lld matches the network saw\n",
              static_cast<long long>(s.inliers), static_cast<long long>(s.matches));
  const auto rate = [](double pairs, double seconds) { return seconds > 0 ? pairs / seconds : 0; };
  std::printf("network: %lld pairs in %lld forwards, %.3f s, %.1f pairs/s; total %.3f s\n",
              static_cast<long long>(s.network_pairs), static_cast<long long>(s.forwards),
              s.network_seconds, rate(static_cast<double>(s.network_pairs), s.network_seconds),
              s.seconds);
  if (s.forwards > 1)
    std::printf(
        "network after the first forward (%.3f s, which builds the pipelines): %.1f "
        "pairs/s\n",
        s.first_forward_seconds,
        rate(static_cast<double>(s.network_pairs - s.first_forward_pairs),
             s.network_seconds - s.first_forward_seconds));
}

}  // namespace

int cmd_colmap_verify(const Args& args) {
  CLI::App app(
      "Verify the matches of a COLMAP feature database with OANet instead of COLMAP's "
      "RANSAC: every pair's matches through the network (side channels ratio and "
      "mutual recomputed from the database's descriptors), the inliers and E (both "
      "cameras with a focal prior: CALIBRATED) or F (UNCALIBRATED) written to "
      "two_view_geometries in one transaction. Then run colmap mapper on the database.",
      "oanet colmap-verify");
  configure_command(app);
  ColmapVerifyCommand o;
  declare_options(app, o);
  if (!parse_command_line(app, args)) return kExitOk;
  ColmapDatabase db(o.database, ColmapDatabase::Access::kReadWrite);
  if (!o.image_path.empty()) check_images(db, o.image_path);
  backends::LoadedModel model =
      backends::load_model(o.checkpoint.empty() ? std::nullopt : std::optional(o.checkpoint),
                           o.device, o.use_ratio, o.use_mutual);
  std::printf("model: %s (step %lld) on %s\n", model.checkpoint.c_str(),
              static_cast<long long>(model.step), model.device.c_str());
  o.verify.settings.filters = model.filters;
  std::optional<ProgressBar> bar;  // made at the first report, which gives the total
  const VerifySummary summary =
      verify_database(*model.backend, db, o.verify, [&](std::int64_t done, std::int64_t total) {
        if (!bar) bar.emplace("colmap-verify", total, "pairs");
        bar->update(done);
      });
  if (bar) bar->finish();
  print_summary(summary, o.database);
  return kExitOk;
}

}  // namespace oanet::cli
