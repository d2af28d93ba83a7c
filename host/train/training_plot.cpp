#include "host/train/training_plot.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <opencv2/imgcodecs.hpp>

#include "host/core/atomic_file.h"
#include "host/core/error.h"
#include "host/train/line_chart.h"

namespace oanet {
namespace {

LineChart loss_chart(const std::vector<LogRow>& rows) {
  std::vector<double> steps, loss, geo;
  for (const LogRow& r : rows) {
    steps.push_back(static_cast<double>(r.step));
    loss.push_back(r.loss);
    double g = 0;
    for (const StageLosses& s : r.stages) g += s.geo;
    geo.push_back(g);
  }
  const std::size_t window = std::max<std::size_t>(1, rows.size() / 50);
  LineChart chart;
  chart.title = "training loss";
  chart.x_label = "step";
  chart.y_label = "loss (sum over stages)";
  chart.y_from_zero = true;
  chart.series.push_back({"loss per step", steps, loss, cv::Scalar(235, 200, 160), 1, false});
  chart.series.push_back({"loss, moving average of " + std::to_string(window), steps,
                          moving_average(loss, window), cv::Scalar(170, 70, 20), 2, false});
  const bool geometry_on = std::any_of(geo.begin(), geo.end(), [](double g) { return g > 0; });
  if (geometry_on)
    chart.series.push_back({"geometry term, moving average", steps, moving_average(geo, window),
                            cv::Scalar(20, 120, 230), 2, false});
  return chart;
}

LineChart validation_chart(const std::vector<LogRow>& rows) {
  std::vector<double> steps, map20, map5, f_score;
  for (const LogRow& r : rows) {
    if (!r.validation) continue;
    steps.push_back(static_cast<double>(r.step + 1));  // validated after this many steps
    map20.push_back(100.0 * r.validation->map20);
    map5.push_back(100.0 * r.validation->map5);
    f_score.push_back(100.0 * r.validation->f_score);
  }
  LineChart chart;
  chart.title = "validation (no RANSAC)";
  chart.x_label = "steps trained";
  chart.y_label = "percent";
  chart.y_from_zero = true;
  chart.series.push_back({"mAP@20 (score)", steps, map20, cv::Scalar(40, 160, 40), 2, true});
  chart.series.push_back({"mAP@5", steps, map5, cv::Scalar(150, 60, 150), 2, true});
  chart.series.push_back({"inlier F-score", steps, f_score, cv::Scalar(60, 60, 200), 2, true});
  return chart;
}

}  // namespace

std::vector<double> moving_average(const std::vector<double>& values, std::size_t window) {
  std::vector<double> out(values.size(), std::nan(""));
  std::deque<double> recent;
  double sum = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) {
      recent.push_back(values[i]);
      sum += values[i];
      if (recent.size() > window) {
        sum -= recent.front();
        recent.pop_front();
      }
    }
    if (!recent.empty()) out[i] = sum / static_cast<double>(recent.size());
  }
  return out;
}

void write_training_plot(const std::vector<LogRow>& rows, const std::string& path) {
  const int panel_width = 640, height = 440;
  cv::Mat canvas(height, 2 * panel_width, CV_8UC3, cv::Scalar(255, 255, 255));
  draw_line_chart(canvas, cv::Rect(0, 0, panel_width, height), loss_chart(rows));
  draw_line_chart(canvas, cv::Rect(panel_width, 0, panel_width, height), validation_chart(rows));
  std::vector<unsigned char> png;
  OANET_CHECK(cv::imencode(".png", canvas, png), "encoding the training plot for ", path,
              " failed");
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()),
                                               png.size()));
}

}  // namespace oanet
