// oanet dump PAIRS OUT.h5: real images + a pairs file with ground truth → the published layout.
// oanet dump --colmap SPARSE_DIR --images DIR OUT.h5: the same from a COLMAP reconstruction, its
// pairs chosen by co-visibility and rotation (host/colmap/colmap_dump.h; docs/colmap.md).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "host/colmap/colmap_dump.h"
#include "host/colmap/model_records.h"
#include "host/core/distinct_outputs.h"
#include "host/data/pairs_file.h"
#include "host/data/real_pair_dump.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {

namespace {

// What `oanet dump` is configured by; the initializers are the defaults.
struct DumpOptions {
  std::vector<std::string> files;  // PAIRS OUTPUT, or OUTPUT alone with --colmap
  std::string images;              // empty: <folder of PAIRS>/images
  std::string colmap;              // a COLMAP model folder instead of PAIRS
  std::string pairs_out;           // empty: <OUTPUT without .h5>_pairs_with_gt.txt
  PairSelectionOptions selection;
  SiftOptions sift;
};

void declare_options(CLI::App& app, DumpOptions& o) {
  app.add_option("FILES", o.files,
                 "PAIRS OUTPUT: the pairs file with ground truth and the .h5 file to write "
                 "(overwritten); with --colmap, OUTPUT alone")
      ->required()
      ->expected(1, 2);
  add_option(app, "images", o.images,
             "folder of the images (default: <folder of PAIRS>/images; required with --colmap)");
  add_option(app, "features", o.sift.features, "SIFT features per image")->check(at_least(8));
  add_option(app, "contrast", o.sift.contrast_threshold, "SIFT contrast threshold");
  add_option(app, "max-size", o.sift.max_size,
             "downscale each image so that its longer side is at most this many pixels before "
             "SIFT (0: full size); coordinates and K stay those of the original pixels")
      ->check(CLI::Range(0, 1 << 16));
  add_max_pixels_option(app, o.sift);
  add_option(app, "colmap", o.colmap,
             "a COLMAP sparse model folder (cameras, images, points3D as .bin or .txt) to take "
             "the pairs and their ground truth from, instead of PAIRS");
  add_option(app, "pairs-out", o.pairs_out,
             "with --colmap: where to write the selected pairs in the 38-token format (default: "
             "OUTPUT with _pairs_with_gt.txt for .h5). K there is each camera's pinhole part in "
             "pixel-centres-at-integers coordinates (COLMAP's principal point - 0.5); for a "
             "distorted camera it is the K of the undistorted image, and the dump's keypoints "
             "are undistorted with the camera's distortion before they are normalized by it");
  add_option(app, "min-shared", o.selection.min_shared_points,
             "with --colmap: the fewest 3-D points both images of a pair must observe")
      ->check(at_least(1));
  add_option(app, "min-rotation", o.selection.min_rotation_deg,
             "with --colmap: the smallest relative rotation of a pair, degrees");
  add_option(app, "max-rotation", o.selection.max_rotation_deg,
             "with --colmap: the largest relative rotation of a pair, degrees");
  add_option(app, "min-overlap", o.selection.min_overlap,
             "with --colmap: the smallest overlap, shared points / the points of the image "
             "with fewer");
  add_option(app, "max-overlap", o.selection.max_overlap, "with --colmap: the largest overlap");
  add_option(app, "max-pairs-per-image", o.selection.max_pairs_per_image,
             "with --colmap: keep at most this many pairs per image, those with the most shared "
             "points first (0: no cap)")
      ->check(at_least(0));
}

void print_summary(const DumpSummary& summary, const std::string& output) {
  for (const std::string& s : summary.skipped) std::fprintf(stderr, "skipped %s\n", s.c_str());
  std::printf("wrote %lld pairs to %s (%zu skipped)\n", static_cast<long long>(summary.written),
              output.c_str(), summary.skipped.size());
}

int dump_colmap(const DumpOptions& o) {
  if (o.files.size() != 1)
    throw UsageError("oanet dump --colmap takes one file, OUTPUT (the pairs come from the model)");
  if (o.images.empty())
    throw UsageError("oanet dump --colmap needs --images, the folder COLMAP reconstructed");
  const std::string why = why_not_pair_selection(o.selection);
  if (!why.empty()) throw UsageError("oanet dump: " + why);
  const std::string& output = o.files[0];
  std::filesystem::path pairs_out = o.pairs_out;
  if (pairs_out.empty()) {
    pairs_out = output;
    pairs_out.replace_extension();
    pairs_out += "_pairs_with_gt.txt";
  }
  check_outputs_are_distinct({{"OUTPUT", output}, {"--pairs-out", pairs_out.string()}});
  std::vector<NamedPath> model_files;
  for (const auto& names : {colmap_files::kBinaryFiles, colmap_files::kTextFiles})
    for (const char* name : names)
      model_files.emplace_back("--colmap", (std::filesystem::path(o.colmap) / name).string());
  check_outputs_are_not_inputs({{"OUTPUT", output}, {"--pairs-out", pairs_out.string()}},
                               model_files);
  const Reconstruction model = read_reconstruction(o.colmap);
  std::printf("%s: %zu cameras, %zu images, %zu points\n", model.source.c_str(),
              model.cameras.size(), model.images.size(), model.points.size());
  std::optional<ProgressBar> bar;  // once the selection has counted the pairs
  const ColmapDumpSummary summary =
      write_colmap_dataset(model, o.selection, o.images, output, pairs_out.string(), o.sift,
                           [&](std::int64_t done, std::int64_t total) {
                             if (!bar) bar.emplace("dump", total, "pairs");
                             bar->update(done);
                           });
  if (bar) bar->finish();
  std::printf("selected %lld pairs, written to %s\n", static_cast<long long>(summary.pairs),
              pairs_out.string().c_str());
  print_summary(summary.dump, output);
  return kExitOk;
}

}  // namespace

int cmd_dump(const Args& args) {
  CLI::App app(
      "Extract SIFT (OpenCV, contrast threshold as in the published dump), match every "
      "keypoint of image 0 to its nearest neighbour in image 1 with ratio and mutual "
      "check (no filtering), normalize by the intrinsics, label by the ground-truth pose "
      "and write the published OANet HDF5 layout. PAIRS is in the SuperGlue "
      "pairs_with_gt format: name0 name1 rot0 rot1 K0(9) K1(9) T_0to1(16) per line. "
      "With --colmap the pairs and their ground truth come from a COLMAP reconstruction "
      "(co-visibility, rotation and overlap rules, docs/colmap.md) and are also written "
      "as a pairs file.",
      "oanet dump");
  configure_command(app);
  DumpOptions o;
  declare_options(app, o);
  if (!parse_command_line(app, args)) return kExitOk;
  if (!o.colmap.empty()) return dump_colmap(o);
  if (o.files.size() != 2) throw UsageError("oanet dump takes PAIRS OUTPUT (or --colmap)");
  const std::string& pairs_path = o.files[0];
  const std::string& output = o.files[1];
  const std::string images =
      o.images.empty() ? (std::filesystem::path(pairs_path).parent_path() / "images").string()
                       : o.images;
  check_outputs_are_not_inputs({{"OUTPUT", output}}, {{"PAIRS", pairs_path}});
  const std::vector<PairEntry> pairs = read_pairs_file(pairs_path);
  ProgressBar bar("dump", static_cast<std::int64_t>(pairs.size()), "pairs");
  const DumpSummary summary =
      write_real_dataset(pairs, pairs_path, images, output, o.sift,
                         [&](std::int64_t done, std::int64_t) { bar.update(done); });
  bar.finish();
  print_summary(summary, output);
  return kExitOk;
}

}  // namespace oanet::cli
