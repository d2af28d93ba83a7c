// oanet synth OUT.h5: a synthetic two-view matching data set in the published dump layout.
#include <cstdio>
#include <string>

#include "host/data/synthetic_pairs.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"

namespace oanet::cli {

namespace {

// What `oanet synth` is configured by; the initializers are the defaults.
struct SynthCommandOptions {
  std::string output;
  SynthOptions synth;
  std::int64_t min_points = 0;  // 0: synth.points, whatever --points says
};

void declare_options(CLI::App& app, SynthCommandOptions& o) {
  app.add_option("OUTPUT", o.output, "the .h5 file to write (overwritten)")->required();
  add_option(app, "pairs", o.synth.pairs, "number of image pairs");
  add_option(app, "points", o.synth.points,
             "correspondences per pair (the maximum with --min-points)");
  add_option(app, "min-points", o.min_points,
             "each pair draws N in [min-points, points]; 0: always --points");
  add_option(app, "outlier-min", o.synth.outlier_min, "smallest outlier fraction of a pair");
  add_option(app, "outlier-max", o.synth.outlier_max, "largest outlier fraction of a pair");
  add_option(app, "noise-min", o.synth.noise_min,
             "smallest keypoint noise of a pair: the per-coordinate sigma, in pixels, of its "
             "finest true-match keypoints (coarser octaves have 2, 4, 8 times it)");
  add_option(app, "noise-max", o.synth.noise_max, "largest keypoint noise of a pair, pixels");
  add_option(app, "near-line-min", o.synth.near_line_min,
             "smallest share of a pair's labelled inliers that are wrong matches near their "
             "epipolar lines (0 with --near-line-max 0: clean labels)");
  add_option(app, "near-line-max", o.synth.near_line_max,
             "largest share of a pair's labelled inliers that are wrong matches near their lines");
  add_option(app, "seed", o.synth.seed, "random seed (same seed, same file)");
}

}  // namespace

int cmd_synth(const Args& args) {
  CLI::App app(
      "Write a synthetic data set in the published OANet HDF5 layout whose statistics "
      "are those of real SIFT matches (docs/data.md): random two-view geometry (scenes "
      "in front of both cameras, fields of view, baselines and turns of real pairs, "
      "keypoint noise in pixels), wrong matches near and off their epipolar lines, "
      "ratio/mutual side information with the laws measured on real dumps, labels "
      "from the true pose. Seeded and reproducible.",
      "oanet synth");
  configure_command(app);
  SynthCommandOptions command;
  declare_options(app, command);
  if (!parse_command_line(app, args)) return kExitOk;
  SynthOptions& o = command.synth;
  o.min_points = command.min_points == 0 ? o.points : command.min_points;
  o.validate();
  const std::string& output = command.output;
  ProgressBar bar("synth", o.pairs, "pairs");
  write_synthetic_dataset(o, output, [&](std::int64_t done, std::int64_t) { bar.update(done); });
  bar.finish();
  std::printf(
      "wrote %lld pairs to %s (%lld-%lld points, outliers %.0f%%-%.0f%%, noise %.2f-%.2f px, "
      "seed %llu)\n",
      static_cast<long long>(o.pairs), output.c_str(), static_cast<long long>(o.min_points),
      static_cast<long long>(o.points), 100 * o.outlier_min, 100 * o.outlier_max, o.noise_min,
      o.noise_max, static_cast<unsigned long long>(o.seed));
  return kExitOk;
}

}  // namespace oanet::cli
