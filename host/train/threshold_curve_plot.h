// The PNG of an evaluation's logit-threshold curve (host/eval/threshold_curve.h), drawn with the
// training curves' line charts: precision against recall of the inliers logit > t, and the inlier
// F-score and RANSAC's mAP on logit ≥ t (and on those that pass the ratio test) against t.
#pragma once
#include <string>
#include <vector>

#include "host/eval/threshold_curve.h"

namespace oanet {

// Draws |curve| of the evaluation of |data_name| and writes the PNG to |path| atomically.
void write_threshold_curve_plot(const std::vector<ThresholdPoint>& curve,
                                const std::string& data_name, const std::string& path);

}  // namespace oanet
