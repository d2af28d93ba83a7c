// oanet dump PAIRS OUT.h5: real images + a pairs file with ground truth → the published layout.
#include <cstdio>
#include <filesystem>
#include <string>

#include "host/data/pairs_file.h"
#include "host/data/real_pair_dump.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"

namespace oanet::cli {

namespace {

// What `oanet dump` is configured by; the initializers are the defaults.
struct DumpOptions {
  std::string pairs, output;
  std::string images;  // empty: <folder of PAIRS>/images
  SiftOptions sift;
};

void declare_options(CLI::App& app, DumpOptions& o) {
  app.add_option("PAIRS", o.pairs, "the pairs file with ground truth")->required();
  app.add_option("OUTPUT", o.output, "the .h5 file to write (overwritten)")->required();
  add_option(app, "images", o.images, "folder of the images (default: <folder of PAIRS>/images)");
  add_option(app, "features", o.sift.features, "SIFT features per image")->check(at_least(8));
  add_option(app, "contrast", o.sift.contrast_threshold, "SIFT contrast threshold");
  add_option(app, "max-size", o.sift.max_size,
             "downscale each image so that its longer side is at most this many pixels before "
             "SIFT (0: full size); coordinates and K stay those of the original pixels")
      ->check(CLI::Range(0, 1 << 16));
}

}  // namespace

int cmd_dump(const Args& args) {
  CLI::App app("Extract SIFT (OpenCV, contrast threshold as in the published dump), match every "
               "keypoint of image 0 to its nearest neighbour in image 1 with ratio and mutual "
               "check (no filtering), normalize by the intrinsics, label by the ground-truth pose "
               "and write the published OANet HDF5 layout. PAIRS is in the SuperGlue "
               "pairs_with_gt format: name0 name1 rot0 rot1 K0(9) K1(9) T_0to1(16) per line.",
               "oanet dump");
  configure_command(app);
  DumpOptions o;
  declare_options(app, o);
  if (!parse_command_line(app, args)) return kExitOk;
  const std::string& pairs_path = o.pairs;
  const std::string& output = o.output;
  const std::string images =
      o.images.empty() ? (std::filesystem::path(pairs_path).parent_path() / "images").string()
                       : o.images;
  const std::vector<PairEntry> pairs = read_pairs_file(pairs_path);
  ProgressBar bar("dump", static_cast<std::int64_t>(pairs.size()), "pairs");
  const DumpSummary summary =
      write_real_dataset(pairs, pairs_path, images, output, o.sift,
                         [&](std::int64_t done, std::int64_t) { bar.update(done); });
  bar.finish();
  for (const std::string& s : summary.skipped) std::fprintf(stderr, "skipped %s\n", s.c_str());
  std::printf("wrote %lld pairs to %s (%zu skipped)\n", static_cast<long long>(summary.written),
              output.c_str(), summary.skipped.size());
  return kExitOk;
}

}  // namespace oanet::cli
