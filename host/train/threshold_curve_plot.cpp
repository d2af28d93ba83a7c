#include "host/train/threshold_curve_plot.h"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "base/atomic_file.h"
#include "base/error.h"
#include "host/train/line_chart.h"

namespace oanet {
namespace {

// 100 × |field| of each point.
template <class Field>
std::vector<double> percent(const std::vector<ThresholdPoint>& curve, Field field) {
  std::vector<double> v;
  for (const ThresholdPoint& p : curve) v.push_back(100 * field(p));
  return v;
}

LineChart precision_recall_chart(const std::vector<ThresholdPoint>& curve,
                                 const std::string& data_name) {
  LineChart chart;
  chart.title = "inliers logit > t, " + data_name;
  chart.x_label = "recall (percent)";
  chart.y_label = "precision (percent)";
  chart.y_from_zero = true;
  char name[64];
  std::snprintf(name, sizeof name, "t from %g to %g", curve.front().threshold,
                curve.back().threshold);
  chart.series.push_back({name,
                          percent(curve, [](const ThresholdPoint& p) { return p.recall; }),
                          percent(curve, [](const ThresholdPoint& p) { return p.precision; }),
                          cv::Scalar(170, 70, 20), 2, true});
  return chart;
}

LineChart threshold_chart(const std::vector<ThresholdPoint>& curve) {
  std::vector<double> t;
  for (const ThresholdPoint& p : curve) t.push_back(p.threshold);
  LineChart chart;
  chart.title = "RANSAC on logit >= t";
  chart.x_label = "logit threshold t";
  chart.y_label = "percent";
  chart.y_from_zero = true;
  chart.legend_low = true;  // the mAPs run near the top
  chart.series.push_back({"mAP@20", t,
                          percent(curve, [](const ThresholdPoint& p) { return p.ransac.map20; }),
                          cv::Scalar(40, 160, 40), 2, true});
  chart.series.push_back({"mAP@5", t,
                          percent(curve, [](const ThresholdPoint& p) { return p.ransac.map5; }),
                          cv::Scalar(150, 60, 150), 2, true});
  chart.series.push_back(
      {"mAP@20, ratio test too", t,
       percent(curve, [](const ThresholdPoint& p) { return p.ratio_ransac.map20; }),
       cv::Scalar(120, 220, 120), 1, true});
  chart.series.push_back(
      {"mAP@5, ratio test too", t,
       percent(curve, [](const ThresholdPoint& p) { return p.ratio_ransac.map5; }),
       cv::Scalar(220, 150, 220), 1, true});
  chart.series.push_back({"inlier F-score (logit > t)", t,
                          percent(curve, [](const ThresholdPoint& p) { return p.f_score; }),
                          cv::Scalar(60, 60, 200), 2, false});
  return chart;
}

}  // namespace

void write_threshold_curve_plot(const std::vector<ThresholdPoint>& curve,
                                const std::string& data_name, const std::string& path) {
  OANET_CHECK(!curve.empty(), "the threshold curve for ", path, " has no point");
  const int panel_width = 640, height = 440;
  cv::Mat canvas(height, 2 * panel_width, CV_8UC3, cv::Scalar(255, 255, 255));
  draw_line_chart(canvas, cv::Rect(0, 0, panel_width, height),
                  precision_recall_chart(curve, data_name));
  draw_line_chart(canvas, cv::Rect(panel_width, 0, panel_width, height), threshold_chart(curve));
  std::vector<unsigned char> png;
  OANET_CHECK(cv::imencode(".png", canvas, png), "encoding the threshold curve plot for ", path,
              " failed");
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()),
                                               png.size()));
}

}  // namespace oanet
