// oanet colmap-compare SPARSE_DIR GT_PAIRS: a COLMAP reconstruction's relative poses against
// ground truth (host/colmap/pose_comparison.h; docs/colmap.md).
#include <cstdio>
#include <string>

#include "host/colmap/pose_comparison.h"
#include "host/data/pairs_file.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"

namespace oanet::cli {

int cmd_colmap_compare(const Args& args) {
  CLI::App app(
      "Compare a COLMAP sparse model's relative poses with ground truth: for every pair "
      "of GT_PAIRS (the 38-token pairs format with T_0to1) whose two images the model "
      "registered, the rotation error and the angle between the translation "
      "directions, median and worst; the camera centres after a similarity alignment to "
      "the GT, and the orientations after the rotation that best aligns them.",
      "oanet colmap-compare");
  configure_command(app);
  std::string model_dir, gt_path;
  bool json = false;
  app.add_option("SPARSE_DIR", model_dir, "the COLMAP model folder (.bin or .txt files)")
      ->required();
  app.add_option("GT_PAIRS", gt_path, "the pairs file with ground truth")->required();
  add_flag(app, "json", json, "print JSON instead of text");
  if (!parse_command_line(app, args)) return kExitOk;
  const Reconstruction model = read_reconstruction(model_dir);
  const std::vector<PairEntry> gt = read_pairs_file(gt_path);
  const PoseComparison c = compare_with_ground_truth(model, gt, gt_path);
  if (json) {
    std::fputs(pose_comparison_json(c, model.source, gt_path).c_str(), stdout);
    return kExitOk;
  }
  std::printf("%s against %s: %zu of %lld GT pairs have both images registered\n",
              model.source.c_str(), gt_path.c_str(), c.pairs.size(),
              static_cast<long long>(c.gt_pairs));
  for (const std::string& name : c.unregistered)
    std::printf("  not registered: %s\n", name.c_str());
  std::printf("rotation error:              median %.3f deg, worst %.3f deg\n",
              c.rotation_deg.median, c.rotation_deg.worst);
  std::printf("translation direction error: median %.3f deg, worst %.3f deg\n",
              c.translation_deg.median, c.translation_deg.worst);
  if (c.aligned_cameras > 0)
    std::printf(
        "camera centres after similarity alignment (%lld cameras, scale %.4g): median "
        "%.4g, worst %.4g GT units\n",
        static_cast<long long>(c.aligned_cameras), c.scale, c.centre_error.median,
        c.centre_error.worst);
  if (c.aligned_cameras > 0)
    std::printf("camera orientations after rotation alignment: median %.3f deg, worst %.3f deg\n",
                c.orientation_deg.median, c.orientation_deg.worst);
  return kExitOk;
}

}  // namespace oanet::cli
