// How good is a reconstruction as pseudo ground truth: for every ground-truth pair (a pairs file
// with T_0to1) whose two images the reconstruction registered, the rotation error and the angle
// between the translation directions of its relative pose and the ground truth's. Relative poses
// do not depend on the reconstruction's gauge (its similarity to the GT frame), so these need no
// alignment. The camera centres are also compared after a similarity (Umeyama) alignment to the
// GT centres, which are chained from the GT pairs, and the cameras' orientations after the
// rotation that best aligns them to the GT's (each image's absolute error; a pair's mixes two).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/colmap/reconstruction.h"
#include "host/data/pairs_file.h"

namespace oanet {

struct PairPoseError {
  std::string image0, image1;
  double rotation_deg = 0;     // angle of R_model · R_gtᵀ
  double translation_deg = 0;  // angle between t_model and t_gt (not folded: the sign is known)
};

struct ErrorSummary {
  double median = 0, worst = 0;
};

struct PoseComparison {
  std::int64_t gt_pairs = 0;
  std::vector<PairPoseError> pairs;            // both images registered, in the GT file's order
  std::vector<std::string> unregistered;       // GT images the model lacks, sorted
  ErrorSummary rotation_deg, translation_deg;  // over |pairs|
  // Camera centres after the similarity alignment, in GT units, and the orientations' errors
  // (angle of R_model · Qᵀ · R_gtᵀ, Q the least-squares rotation of the orientations); cameras =
  // how many were aligned (those the GT pairs chain to the first one; 0 when fewer than 3).
  std::int64_t aligned_cameras = 0;
  ErrorSummary centre_error, orientation_deg;
  double scale = 0;  // model units → GT units
};

// Throws oanet::Error naming |gt_path| when no GT pair has both images registered.
PoseComparison compare_with_ground_truth(const Reconstruction& model,
                                         const std::vector<PairEntry>& gt,
                                         const std::string& gt_path);

// The comparison as JSON (one object: counts, the summaries, every pair).
std::string pose_comparison_json(const PoseComparison& c, const std::string& model,
                                 const std::string& gt_path);

}  // namespace oanet
