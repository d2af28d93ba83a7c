// A picture of one pair's correspondences: the two images side by side (frames of their true
// aspect ratio, each fitted to its panel, with the keypoints; synthetic pairs have no pixels),
// a line per correspondence, green for a ground-truth inlier and red for an outlier. Two rows:
// every putative match, then only the matches the network keeps (logit > 0), so the figure
// shows what the network filtered out.
#pragma once
#include <string>
#include <vector>

#include "host/data/pair_record.h"

namespace oanet {

// |record|: the pair as stored (pixel coordinates come from its intrinsics); |logits|: N, the
// network's last-stage logits for the same N correspondences; |geod_th|: obj_geod_th.
// Writes a PNG to |path| atomically. Throws oanet::Error when N differs.
void write_match_visualization(const PairRecord& record, const std::vector<double>& logits,
                               double geod_th, const std::string& title, const std::string& path);

}  // namespace oanet
