#include "host/eval/metrics.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"

namespace oanet {
namespace {

// np.histogram bin of |x| over kAccuracyEdgesDeg, or −1 outside.
int histogram_bin(double x) {
  const double last = kAccuracyEdgesDeg.back();
  if (!(x >= kAccuracyEdgesDeg.front() && x <= last)) return -1;  // NaN lands here too
  if (x == last) return static_cast<int>(kAccuracyEdgesDeg.size()) - 2;
  for (std::size_t b = 0; b + 1 < kAccuracyEdgesDeg.size(); ++b)
    if (x < kAccuracyEdgesDeg[b + 1]) return static_cast<int>(b);
  return -1;
}

}  // namespace

double median_value(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end(), [](double a, double b) {  // NaN last
    return std::isnan(b) ? !std::isnan(a) : a < b;
  });
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

PoseAccuracy pose_accuracy(const std::vector<double>& errors_deg) {
  PoseAccuracy a;
  a.pairs = static_cast<std::int64_t>(errors_deg.size());
  if (errors_deg.empty()) return a;
  std::array<double, 6> counts{};
  for (double e : errors_deg)
    if (int b = histogram_bin(e); b >= 0) counts[b] += 1;
  double running = 0;
  for (std::size_t b = 0; b < counts.size(); ++b) {
    running += counts[b] / static_cast<double>(errors_deg.size());
    a.cumulative[b] = running;
  }
  a.map5 = a.cumulative[0];
  a.map10 = (a.cumulative[0] + a.cumulative[1]) / 2;
  a.map20 = (a.cumulative[0] + a.cumulative[1] + a.cumulative[2] + a.cumulative[3]) / 4;
  a.median_deg = median_value(errors_deg);
  return a;
}

Classification classify_pair(const std::vector<double>& logits, const std::vector<float>& ys,
                             double geod_th, double logit_threshold) {
  OANET_CHECK(logits.size() == ys.size(), "classification: ", logits.size(), " logits but ",
              ys.size(), " labels");
  double tp = 0, predicted = 0, actual = 0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const bool pred = logits[i] > logit_threshold, gt = is_ground_truth_inlier(ys[i], geod_th);
    tp += pred && gt;
    predicted += pred;
    actual += gt;
  }
  Classification c;
  c.no_predicted = predicted == 0;
  c.no_inliers = actual == 0;
  c.precision = c.no_predicted ? 0.0 : tp / predicted;
  c.recall = c.no_inliers ? 0.0 : tp / actual;
  c.f_score = 2 * c.precision * c.recall / (c.precision + c.recall + 1e-15);
  return c;
}

}  // namespace oanet
