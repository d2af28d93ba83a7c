#include "host/eval/threshold_curve.h"

#include <algorithm>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "base/atomic_file.h"

namespace oanet {
namespace {

constexpr int kGridSteps = 8;  // each side of 0
constexpr double kGridStep = 0.5;

double max_error_deg(const PoseError& e) {
  return std::max(e.rotation, e.translation) * 180.0 / std::numbers::pi;
}

void print_map(std::ostringstream& o, const PoseAccuracy& a) {
  char text[96];
  std::snprintf(text, sizeof text, ",%.17g,%.17g,%.17g", a.map5, a.map10, a.map20);
  o << text;
}

}  // namespace

std::vector<double> curve_thresholds(double also) {
  std::vector<double> grid;
  for (int k = -kGridSteps; k <= kGridSteps; ++k) grid.push_back(k * kGridStep);
  if (std::find(grid.begin(), grid.end(), also) == grid.end()) grid.push_back(also);
  std::sort(grid.begin(), grid.end());
  return grid;
}

ThresholdPoint summarize_threshold(double threshold,
                                   const std::vector<PairThresholdResult>& pairs) {
  ThresholdPoint p;
  p.threshold = threshold;
  std::vector<double> ransac, ratio_ransac;
  const auto n = static_cast<double>(pairs.size());
  for (const PairThresholdResult& r : pairs) {
    p.precision += r.classification.precision / n;
    p.recall += r.classification.recall / n;
    p.f_score += r.classification.f_score / n;
    p.pairs_without_predictions += r.classification.no_predicted;
    p.ransac_matches += static_cast<double>(r.ransac_matches) / n;
    p.ratio_ransac_matches += static_cast<double>(r.ratio_ransac_matches) / n;
    ransac.push_back(max_error_deg(r.ransac));
    ratio_ransac.push_back(max_error_deg(r.ratio_ransac));
  }
  p.ransac = pose_accuracy(ransac);
  p.ratio_ransac = pose_accuracy(ratio_ransac);
  return p;
}

std::string threshold_curve_csv(const std::vector<ThresholdPoint>& curve) {
  std::ostringstream o;
  o << "threshold,precision,recall,f_score,pairs_without_predictions,ransac_matches,ransac_map5,"
       "ransac_map10,ransac_map20,ratio_ransac_matches,ratio_ransac_map5,ratio_ransac_map10,"
       "ratio_ransac_map20\n";
  for (const ThresholdPoint& p : curve) {
    char text[160];
    std::snprintf(text, sizeof text, "%.17g,%.17g,%.17g,%.17g,%lld,%.17g", p.threshold,
                  p.precision, p.recall, p.f_score,
                  static_cast<long long>(p.pairs_without_predictions), p.ransac_matches);
    o << text;
    print_map(o, p.ransac);
    std::snprintf(text, sizeof text, ",%.17g", p.ratio_ransac_matches);
    o << text;
    print_map(o, p.ratio_ransac);
    o << "\n";
  }
  return o.str();
}

void write_threshold_curve_csv(const std::vector<ThresholdPoint>& curve, const std::string& path) {
  write_file_atomically(path, threshold_curve_csv(curve));
}

std::string format_threshold_curve(const std::vector<ThresholdPoint>& curve) {
  std::ostringstream o;
  char line[256];
  o << "Logit threshold t: P/R/F of the inliers logit > t; RANSAC on the n matches with logit "
       ">= t, and on the n_ratio of them that pass the ratio test (percent, n mean per pair)\n";
  std::snprintf(line, sizeof line, "%6s %7s %7s %7s %8s %7s %7s %7s %8s %7s %7s %7s\n", "t", "P",
                "R", "F", "n", "mAP@5", "mAP@10", "mAP@20", "n_ratio", "mAP@5", "mAP@10",
                "mAP@20");
  o << line;
  for (const ThresholdPoint& p : curve) {
    std::snprintf(line, sizeof line,
                  "%6.2f %7.2f %7.2f %7.2f %8.1f %7.2f %7.2f %7.2f %8.1f %7.2f %7.2f %7.2f\n",
                  p.threshold, 100 * p.precision, 100 * p.recall, 100 * p.f_score,
                  p.ransac_matches, 100 * p.ransac.map5, 100 * p.ransac.map10,
                  100 * p.ransac.map20, p.ratio_ransac_matches, 100 * p.ratio_ransac.map5,
                  100 * p.ratio_ransac.map10, 100 * p.ratio_ransac.map20);
    o << line;
  }
  return o.str();
}

}  // namespace oanet
