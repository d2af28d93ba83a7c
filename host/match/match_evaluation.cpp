#include "host/match/match_evaluation.h"

#include <cmath>

#include "base/error.h"
#include "host/data/pose_labels.h"

namespace oanet {

Sample ground_truth_sample(const MatchResult& r, const std::array<double, 9>& R,
                           const std::array<double, 3>& t, std::int64_t index) {
  const double length = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  OANET_CHECK(std::isfinite(length) && length > 0, "pair ", index,
              ": the ground-truth translation has length ", length);
  Sample s;
  s.index = index;
  s.points = static_cast<std::int64_t>(r.used.size());
  OANET_CHECK(r.calibrated, "pair ", index, ": evaluating a pose needs the intrinsics");
  s.xs = r.calibrated_xs;  // the protocol's K-normalized coordinates, also in fundamental mode
  s.ys.resize(r.used.size());
  const std::array<double, 3> unit = {t[0] / length, t[1] / length, t[2] / length};
  episym_labels(s.xs.data(), s.points, unit_essential(R, unit), s.ys.data());
  for (int i = 0; i < 9; ++i) s.R[i] = static_cast<float>(R[i]);
  for (int i = 0; i < 3; ++i) s.t[i] = static_cast<float>(unit[i]);
  return s;
}

PairPrediction prediction_of(const MatchResult& r) {
  PairPrediction p;
  p.logits = r.logits;
  p.e = r.network_E;  // the protocol runs its own RANSAC
  return p;
}

}  // namespace oanet
