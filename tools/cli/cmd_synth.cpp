// oanet synth OUT.h5: a synthetic two-view matching data set in the published dump layout.
#include <cstdio>

#include "host/data/synthetic_pairs.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"

namespace oanet::cli {

int cmd_synth(const Args& args) {
  ArgParser p("synth",
              "Write a synthetic data set in the published OANet HDF5 layout: random two-view "
              "geometry (scenes in front of both cameras, realistic intrinsics and baselines, "
              "pixel noise), outliers like real mismatches, ratio/mutual side information, "
              "labels from the true pose. Seeded and reproducible.");
  p.positional("OUTPUT", "the .h5 file to write (overwritten)")
      .option("pairs", "100", "number of image pairs")
      .option("points", "2000", "correspondences per pair (the maximum with --min-points)")
      .option("min-points", "0", "each pair draws N in [min-points, points]; 0: always --points")
      .option("outlier-min", "0.1", "smallest outlier fraction of a pair")
      .option("outlier-max", "0.95", "largest outlier fraction of a pair")
      .option("seed", "0", "random seed (same seed, same file)");
  if (!p.parse(args)) return kExitOk;
  SynthOptions o;
  o.pairs = p.get_int64("pairs");
  o.points = p.get_int64("points");
  o.min_points = p.get_int64("min-points") == 0 ? o.points : p.get_int64("min-points");
  o.outlier_min = p.get_double("outlier-min");
  o.outlier_max = p.get_double("outlier-max");
  o.seed = static_cast<std::uint64_t>(p.get_int64("seed"));
  o.validate();
  const std::string output = p.get("OUTPUT");
  ProgressBar bar("synth", o.pairs, "pairs");
  write_synthetic_dataset(o, output, [&](std::int64_t done, std::int64_t) { bar.update(done); });
  bar.finish();
  std::printf("wrote %lld pairs to %s (%lld-%lld points, outliers %.0f%%-%.0f%%, seed %llu)\n",
              static_cast<long long>(o.pairs), output.c_str(), static_cast<long long>(o.min_points),
              static_cast<long long>(o.points), 100 * o.outlier_min, 100 * o.outlier_max,
              static_cast<unsigned long long>(o.seed));
  return kExitOk;
}

}  // namespace oanet::cli
