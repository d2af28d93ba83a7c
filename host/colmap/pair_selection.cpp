#include "host/colmap/pair_selection.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "host/core/error.h"

namespace oanet {

std::string why_not_pair_selection(const PairSelectionOptions& o) {
  std::ostringstream why;
  if (o.min_shared_points < 1)
    why << "the minimum of shared points is " << o.min_shared_points << "; it must be >= 1";
  else if (!(o.min_rotation_deg >= 0 && o.min_rotation_deg <= o.max_rotation_deg &&
             o.max_rotation_deg <= 180))
    why << "the rotation range [" << o.min_rotation_deg << ", " << o.max_rotation_deg
        << "] degrees is not ordered within [0, 180]";
  else if (!(o.min_overlap >= 0 && o.min_overlap <= o.max_overlap && o.max_overlap <= 1))
    why << "the overlap range [" << o.min_overlap << ", " << o.max_overlap
        << "] is not ordered within [0, 1]";
  else if (o.max_pairs_per_image < 0)
    why << "the cap of pairs per image is " << o.max_pairs_per_image << "; it must be >= 0";
  return why.str();
}

double rotation_angle_deg(const Eigen::Matrix3d& R) {
  // atan2 of sin and cos, not acos of the trace alone: exact near 0° too.
  const Eigen::Vector3d axis(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(axis.norm() / 2, (R.trace() - 1) / 2) * 180 / M_PI;
}

std::vector<SelectedPair> select_pairs(const Reconstruction& model, const PairSelectionOptions& o) {
  const std::string why = why_not_pair_selection(o);
  OANET_CHECK(why.empty(), "pair selection: ", why);
  // Shared 3-D points per pair of images, from the tracks (an image counted once per track).
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::int64_t> shared;
  std::map<std::uint32_t, std::int64_t> observed;
  std::vector<std::uint32_t> seen;
  for (const auto& [id, point] : model.points) {
    seen.clear();
    for (const TrackElement& e : point.track) seen.push_back(e.image_id);
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    for (std::size_t i = 0; i < seen.size(); ++i) {
      ++observed[seen[i]];
      for (std::size_t j = i + 1; j < seen.size(); ++j) ++shared[{seen[i], seen[j]}];
    }
  }
  std::vector<SelectedPair> candidates;
  for (const auto& [ids, count] : shared) {
    if (count < o.min_shared_points) continue;
    const ColmapImage& a = model.images.at(ids.first);
    const ColmapImage& b = model.images.at(ids.second);
    SelectedPair p{ids.first, ids.second, count, rotation_angle_deg(relative_pose(a, b).R), 0};
    p.overlap = static_cast<double>(count) /
                static_cast<double>(std::min(observed.at(ids.first), observed.at(ids.second)));
    if (p.rotation_deg < o.min_rotation_deg || p.rotation_deg > o.max_rotation_deg) continue;
    if (p.overlap < o.min_overlap || p.overlap > o.max_overlap) continue;
    candidates.push_back(p);
  }
  if (o.max_pairs_per_image > 0) {
    std::sort(candidates.begin(), candidates.end(),
              [](const SelectedPair& x, const SelectedPair& y) {
                return std::tuple(-x.shared_points, x.image0, x.image1) <
                       std::tuple(-y.shared_points, y.image0, y.image1);
              });
    std::map<std::uint32_t, int> pairs_of;
    std::vector<SelectedPair> kept;
    for (const SelectedPair& p : candidates)
      if (pairs_of[p.image0] < o.max_pairs_per_image &&
          pairs_of[p.image1] < o.max_pairs_per_image) {
        ++pairs_of[p.image0];
        ++pairs_of[p.image1];
        kept.push_back(p);
      }
    candidates = std::move(kept);
    std::sort(candidates.begin(), candidates.end(),
              [](const SelectedPair& x, const SelectedPair& y) {
                return std::tie(x.image0, x.image1) < std::tie(y.image0, y.image1);
              });
  }
  return candidates;
}

}  // namespace oanet
