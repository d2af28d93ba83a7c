// oanet match IMG0 IMG1 [--checkpoint CKPT.h5] [--K0 fx,fy,cx,cy --K1 … | --intrinsics FILE]:
// SIFT, nearest-neighbour matches, OANet, E/F and the pose of one image pair (host/match); or
// oanet match --pairs PAIRS.txt --images DIR --out DIR for every pair of a pairs file, or
// --images DIR --exhaustive / --sequential K --out DIR for pairs made from a folder
// (tools/cli/match_pairs.h).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "backends/model_loading.h"
#include "base/error.h"
#include "host/core/distinct_outputs.h"
#include "host/data/sift_matching.h"
#include "host/match/default_model.h"
#include "host/match/intrinsics_sources.h"
#include "host/match/match_drawing.h"
#include "host/match/match_filters.h"
#include "host/match/match_report.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/match_pairs.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {
namespace {

// What `oanet match` is configured by; the initializers are the defaults.
struct MatchOptions {
  std::string image0, image1;
  std::string checkpoint;  // empty: the default model (host/match/default_model.h)
  std::string K0, K1, intrinsics;
  backends::DeviceChoice device;
  MatchSettings settings;
  int use_ratio = kFromCheckpoint, use_mutual = kFromCheckpoint;
  std::string json, draw;
  DrawOptions drawing;
  PairsRun pairs;
};

void declare_options(CLI::App& app, MatchOptions& o) {
  app.add_option("IMG0", o.image0, "the first image (any format OpenCV reads)");
  app.add_option("IMG1", o.image1, "the second image");
  add_option(app, "checkpoint", o.checkpoint, "model checkpoint (.h5; see tools/"
             "import_pytorch_checkpoint.py for PyTorch ones)");
  add_option(app, "K0", o.K0, "intrinsics of IMG0 as fx,fy,cx,cy (pixels; also IMG1's without "
             "--K1)");
  add_option(app, "K1", o.K1, "intrinsics of IMG1 as fx,fy,cx,cy");
  add_option(app, "intrinsics", o.intrinsics, "a file with the intrinsics: 'K0 fx fy cx cy' and "
             "'K1 fx fy cx cy' lines, or one pairs-file line without the pose");
  add_option(app, "features", o.settings.sift.features, "SIFT keypoints per image")
      ->check(at_least(8));
  add_option(app, "max-size", o.settings.sift.max_size, "downscale images to this longer side for "
             "SIFT (0: full size); outputs stay in original pixels")->check(at_least(0));
  add_max_pixels_option(app, o.settings.sift);
  add_side_channel_options(app, o.use_ratio, o.use_mutual);
  add_device_option(app, o.device);
  add_flag(app, "ransac", o.settings.ransac, "E by RANSAC on the network's inliers (logit >= 0) "
           "instead of the network's E");
  add_option(app, "ransac-threshold", o.settings.ransac_options.threshold,
             "RANSAC threshold (normalized image units)");
  add_option(app, "ransac-prob", o.settings.ransac_options.probability, "RANSAC confidence");
  add_option(app, "ransac-iterations", o.settings.ransac_options.iterations,
             "RANSAC iterations at most")->check(at_least(1));
  add_option(app, "json", o.json, "write everything (keypoints, matches, logits, mask, matrices, "
             "timings) as JSON to this path");
  add_option(app, "draw", o.draw, "write a PNG of the images with the kept matches coloured by "
             "weight");
  add_flag(app, "draw-rejected", o.drawing.rejected, "--draw also the rejected matches, faint");
  add_option(app, "draw-width", o.drawing.max_width, "--draw scales pictures wider than this "
             "down")->check(at_least(64));
  add_option(app, "draw-max", o.drawing.max_lines, "--draw shows at most this many kept matches, "
             "spread over the image")->check(at_least(1));
  add_option(app, "pairs", o.pairs.pairs_file, "match every pair of this pairs file (name0 "
             "name1 [rot0 rot1 K0 K1 [T_0to1]] per line) instead of IMG0 IMG1");
  add_option(app, "images", o.pairs.images, "--pairs: folder of the images (default: <folder of "
             "PAIRS>/images)");
  add_option(app, "out", o.pairs.out, "--pairs: folder for one JSON per pair and the summary");
  add_flag(app, "exhaustive", o.pairs.exhaustive, "match every pair of the --images folder's "
           "images (sorted by name) instead of --pairs");
  add_option(app, "sequential", o.pairs.sequential, "match each image of the --images folder "
             "(sorted by name) with its next K instead of --pairs")->check(at_least(1));
  add_option(app, "batch", o.pairs.batch, "many pairs: pairs of the same N per forward (0: the "
             "device's default)")->check(at_least(0));
  add_option(app, "cache-mib", o.pairs.cache_mib, "many pairs: memory for the features of the "
             "images in use, MiB (each image is extracted once while they fit)")
      ->check(at_least(1));
}

std::optional<CameraPair> cameras_of(const MatchOptions& o) {
  if (!o.intrinsics.empty()) {
    if (!o.K0.empty() || !o.K1.empty())
      throw UsageError("give the intrinsics either as --K0/--K1 or as --intrinsics, not both");
    return read_intrinsics_file(o.intrinsics);
  }
  if (o.K0.empty()) {
    if (!o.K1.empty()) throw UsageError("--K1 needs --K0 (--K0 alone is used for both images)");
    return std::nullopt;
  }
  CameraPair c;
  c.K0 = parse_intrinsics_option(o.K0, "--K0");
  c.K1 = o.K1.empty() ? c.K0 : parse_intrinsics_option(o.K1, "--K1");
  return c;
}

void check_mode(const MatchOptions& o) {
  check_options("oanet match", [&] { o.settings.ransac_options.validate(); });
  const bool single = !o.image0.empty() || !o.image1.empty();
  const int lists = !o.pairs.pairs_file.empty() + o.pairs.exhaustive + (o.pairs.sequential > 0);
  const bool many = lists > 0;
  if (single == many)
    throw UsageError("give IMG0 IMG1, or --pairs PAIRS.txt --out DIR, or --images DIR "
                     "--exhaustive (or --sequential K) --out DIR (see oanet match --help)");
  if (single && (o.image0.empty() || o.image1.empty()))
    throw UsageError("oanet match needs two images, IMG0 and IMG1");
  if (lists > 1) throw UsageError("give one of --pairs, --exhaustive and --sequential");
  if (many && o.pairs.pairs_file.empty() && o.pairs.images.empty())
    throw UsageError("--exhaustive and --sequential make the pairs of --images DIR: give it");
  if (many && o.pairs.out.empty()) throw UsageError("many pairs need --out DIR");
  if (many && (!o.K0.empty() || !o.K1.empty() || !o.intrinsics.empty() || !o.json.empty() ||
               !o.draw.empty()))
    throw UsageError("--pairs takes the intrinsics from the pairs file and writes into --out; "
                     "--K0, --K1, --intrinsics, --json and --draw are for one pair");
}

// EXIF that was there but could not be used: one line on stderr naming the K used instead.
void warn_about_exif(const std::string& image, const ImageIntrinsics& k) {
  if (k.warning.empty()) return;
  std::fprintf(stderr, "oanet match: warning: %s: %s; K from %s instead\n", image.c_str(),
               k.warning.c_str(),
               k.source == KSource::kPrior ? "the prior f = 1.2 max(w, h)" : "none (F alone)");
}

int match_one_pair(const MatchOptions& o) {
  check_outputs_are_not_inputs({{"--json", o.json}, {"--draw", o.draw}},
                               {{"IMG0", o.image0},
                                {"IMG1", o.image1},
                                {"--checkpoint", o.checkpoint},
                                {"--intrinsics", o.intrinsics}});
  const std::optional<CameraPair> given = cameras_of(o);
  const cv::Mat image0 = load_image(o.image0, o.settings.sift.max_pixels);
  const cv::Mat image1 = load_image(o.image1, o.settings.sift.max_pixels);
  ImageIntrinsics k0 = image_intrinsics(given ? std::optional(given->K0) : std::nullopt,
                                        o.image0, image0.size());
  ImageIntrinsics k1 = image_intrinsics(given ? std::optional(given->K1) : std::nullopt,
                                        o.image1, image1.size());
  const std::optional<std::string> checkpoint =
      o.checkpoint.empty() ? std::nullopt : std::optional(o.checkpoint);
  const MatchModels models = match_models(checkpoint);
  const bool known = knows_both(k0, k1);
  const std::string& chosen = model_for_pair(models, known);
  backends::LoadedModel model = backends::load_model(chosen, o.device, o.use_ratio, o.use_mutual);
  const std::optional<CameraPair> cameras = complete_cameras(
      k0, image0.size(), k1, image1.size(), model.backend->config().use_fundamental);
  warn_about_exif(o.image0, k0);
  warn_about_exif(o.image1, k1);
  MatchSettings settings = o.settings;
  settings.filters = model.filters;
  const MatchResult result =
      match_images(*model.backend, image0, image1, cameras, settings, o.image0, o.image1);
  MatchContext context;
  context.image0 = o.image0, context.image1 = o.image1;
  context.size0 = image0.size(), context.size1 = image1.size();
  context.cameras = cameras;
  context.checkpoint = model.checkpoint, context.device = model.device;
  context.settings = settings;
  context.source0 = k0.source, context.source1 = k1.source;
  context.detail0 = k0.detail, context.detail1 = k1.detail;
  context.model_choice = model_choice_reason(models, chosen, known);
  std::fputs(match_summary(result, context).c_str(), stdout);
  if (!o.json.empty()) {
    write_match_report(result, context, o.json);
    std::printf("wrote %s\n", o.json.c_str());
  }
  if (!o.draw.empty()) {
    const DrawingSummary drawn = write_match_drawing(image0, image1, result, o.drawing, o.draw);
    if (drawn.left_out() > 0)
      std::fprintf(stderr, "oanet match: --draw shows %zu of the %zu kept matches, spread over the "
                   "image; %zu left out (--draw-max)\n", drawn.drawn, drawn.kept, drawn.left_out());
    std::printf("wrote %s\n", o.draw.c_str());
  }
  return kExitOk;
}

}  // namespace

int cmd_match(const Args& args) {
  CLI::App app("Match two images with OANet: SIFT (as the published dump), nearest neighbours "
               "with ratio and mutual, the network's per-match logit, weight relu(tanh(logit)) "
               "and inlier flag (logit > 0), E and F, and R, t by recoverPose (the published "
               "protocol; --ransac for RANSAC on the inliers). Without intrinsics: K from EXIF, "
               "else a fundamental-mode model shipped with the default one, else the prior f = "
               "1.2 max(w, h). --pairs matches every pair of a pairs file (--exhaustive, "
               "--sequential: of a folder), each image's features extracted once, and evaluates "
               "those with ground truth as `oanet eval` does.",
               "oanet match");
  configure_command(app);
  MatchOptions o;
  declare_options(app, o);
  if (!parse_command_line(app, args)) return kExitOk;
  check_mode(o);
  o.device.auto_shape.points = o.settings.sift.features;
  if (!o.image0.empty()) return match_one_pair(o);
  o.device.auto_shape.batch = o.pairs.batch > 0 ? o.pairs.batch : backends::kAutoMaxBatch;
  PairsRun run = o.pairs;
  run.threads = o.device.threads;
  const std::vector<PairEntry> pairs = pairs_of(run);
  const MatchModels models =
      match_models(o.checkpoint.empty() ? std::nullopt : std::optional(o.checkpoint));
  return match_pairs(
      run, pairs, models,
      [&](const std::string& checkpoint) {
        return backends::load_model(checkpoint, o.device, o.use_ratio, o.use_mutual);
      },
      o.settings);
}

}  // namespace oanet::cli
