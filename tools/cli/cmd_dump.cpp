// oanet dump PAIRS OUT.h5: real images + a pairs file with ground truth → the published layout.
#include <cstdio>
#include <filesystem>

#include "host/data/pairs_file.h"
#include "host/data/real_pair_dump.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"

namespace oanet::cli {

int cmd_dump(const Args& args) {
  ArgParser p("dump",
              "Extract SIFT (OpenCV, contrast threshold as in the published dump), match every "
              "keypoint of image 0 to its nearest neighbour in image 1 with ratio and mutual "
              "check (no filtering), normalize by the intrinsics, label by the ground-truth pose "
              "and write the published OANet HDF5 layout. PAIRS is in the SuperGlue "
              "pairs_with_gt format: name0 name1 rot0 rot1 K0(9) K1(9) T_0to1(16) per line.");
  p.positional("PAIRS", "the pairs file with ground truth")
      .positional("OUTPUT", "the .h5 file to write (overwritten)")
      .option("images", "", "folder of the images (default: <folder of PAIRS>/images)")
      .option("features", "2000", "SIFT features per image")
      .option("contrast", "1e-5", "SIFT contrast threshold");
  if (!p.parse(args)) return kExitOk;
  const std::string pairs_path = p.get("PAIRS"), output = p.get("OUTPUT");
  std::string images = p.get("images");
  if (images.empty())
    images = (std::filesystem::path(pairs_path).parent_path() / "images").string();
  SiftOptions sift;
  sift.features = p.get_int("features");
  sift.contrast_threshold = p.get_double("contrast");
  if (sift.features < 8) throw UsageError("oanet dump: --features must be at least 8");
  const std::vector<PairEntry> pairs = read_pairs_file(pairs_path);
  ProgressBar bar("dump", static_cast<std::int64_t>(pairs.size()), "pairs");
  const DumpSummary summary =
      write_real_dataset(pairs, pairs_path, images, output, sift,
                         [&](std::int64_t done, std::int64_t) { bar.update(done); });
  bar.finish();
  for (const std::string& s : summary.skipped) std::fprintf(stderr, "skipped %s\n", s.c_str());
  std::printf("wrote %lld pairs to %s (%zu skipped)\n", static_cast<long long>(summary.written),
              output.c_str(), summary.skipped.size());
  return kExitOk;
}

}  // namespace oanet::cli
