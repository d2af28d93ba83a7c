// Which validation metric picks checkpoint_best.h5 (`oanet train --select`). The published code
// keeps the best mAP@20 without RANSAC; on small real data sets that score stays 0 for a long
// time and the first checkpoint is never replaced, so the default here is mAP@20 after RANSAC on
// the network's inliers, which moves from the first validations on. A tie goes to the later step.
#pragma once
#include <string>

#include "host/train/validation.h"

namespace oanet {

enum class Selection { kMap20, kMap20Ransac, kMap5Ransac, kF1 };

inline constexpr Selection kDefaultSelection = Selection::kMap20Ransac;

// "map20" | "map20_ransac" | "map5_ransac" | "f1"; throws oanet::Error listing them otherwise.
Selection parse_selection(const std::string& name);
const char* selection_name(Selection selection);

// Whether the metric needs the RANSAC pass of the validation.
bool needs_ransac(Selection selection);
double selection_score(const ValidationResult& result, Selection selection);
// |score| replaces |best|: at least as good (a tie goes to the later step).
inline bool improves(double score, double best) { return score >= best; }

}  // namespace oanet
