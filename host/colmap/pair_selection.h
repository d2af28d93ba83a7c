// Choosing training pairs from a reconstruction as the published data sets did: two images that
// share enough 3-D points (co-visibility, as YFCC100M and PhotoTourism pairs were chosen), whose
// relative rotation lies in a range, optionally whose overlap lies in a range (as MegaDepth's
// overlap score does, here from the sparse points), and at most so many pairs per image.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/colmap/reconstruction.h"

namespace oanet {

struct PairSelectionOptions {
  int min_shared_points = 100;   // M: 3-D points both images observe
  double min_rotation_deg = 0;   // relative rotation angle of T_0to1
  double max_rotation_deg = 60;  // the shared Strecha scenes' rule
  double min_overlap = 0;        // shared / min(points of image 0, points of image 1)
  double max_overlap = 1;
  int max_pairs_per_image = 0;  // 0: no cap
};

// Empty when |o| is consistent (ranges ordered, within [0, 180]° and [0, 1], counts ≥ 0);
// otherwise what is wrong, naming the option.
std::string why_not_pair_selection(const PairSelectionOptions& o);

struct SelectedPair {
  std::uint32_t image0 = 0, image1 = 0;  // image ids, image0 < image1
  std::int64_t shared_points = 0;
  double rotation_deg = 0;
  double overlap = 0;
};

// The pairs of |model| that pass every rule, in the order of (image0, image1) ids. With a cap,
// candidates are taken best first (most shared points; ties by ids) and a pair is kept while
// both its images have fewer than the cap, so no image is in more than max_pairs_per_image
// pairs. Deterministic: the same model and options give the same pairs. Throws oanet::Error for
// inconsistent options.
std::vector<SelectedPair> select_pairs(const Reconstruction& model, const PairSelectionOptions& o);

// The angle of a rotation matrix in degrees, in [0, 180].
double rotation_angle_deg(const Eigen::Matrix3d& R);

}  // namespace oanet
