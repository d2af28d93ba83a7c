#include "host/train/training_plot.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <opencv2/imgcodecs.hpp>

#include "base/atomic_file.h"
#include "base/error.h"
#include "host/train/line_chart.h"
#include "host/train/training_log.h"

namespace oanet {
namespace {

// The trailing mean of the last |window| finite values added (NaN before the first).
class MovingAverage {
 public:
  explicit MovingAverage(std::size_t window) : window_(window) {}
  double add(double value) {
    if (std::isfinite(value)) {
      recent_.push_back(value);
      sum_ += value;
      if (recent_.size() > window_) {
        sum_ -= recent_.front();
        recent_.pop_front();
      }
    }
    return recent_.empty() ? std::nan("") : sum_ / static_cast<double>(recent_.size());
  }

 private:
  std::size_t window_;
  std::deque<double> recent_;
  double sum_ = 0;
};

// Which of |count| items a curve keeps: every |stride|-th, and the last.
struct Thinning {
  explicit Thinning(std::size_t n)
      : count(n), stride(std::max<std::size_t>(1, (n + kMaxPlotPoints - 1) / kMaxPlotPoints)) {}
  bool keeps(std::size_t index) const { return index % stride == 0 || index + 1 == count; }
  std::size_t count, stride;
};

}  // namespace

TrainingCurves read_training_curves(const std::string& log_path, int stages) {
  std::size_t rows = 0, validations = 0;
  visit_training_log(log_path, stages, [&](const LogRow& r) {
    ++rows;
    validations += r.validation.has_value();
  });
  TrainingCurves c;
  c.window = std::max<std::size_t>(1, rows / 50);
  const Thinning row_points(rows), validation_points(validations);
  MovingAverage loss(c.window), geo(c.window);
  std::size_t row = 0, validation = 0;
  visit_training_log(log_path, stages, [&](const LogRow& r) {
    double g = 0;
    for (const StageLosses& s : r.stages) g += s.geo;
    c.geometry_on = c.geometry_on || g > 0;
    const double loss_average = loss.add(r.loss), geo_average = geo.add(g);
    if (row_points.keeps(row++)) {
      c.steps.push_back(static_cast<double>(r.step));
      c.loss.push_back(r.loss);
      c.loss_average.push_back(loss_average);
      c.geo_average.push_back(geo_average);
    }
    if (r.validation && validation_points.keeps(validation++)) {
      c.validated_after.push_back(static_cast<double>(r.step + 1));
      c.map20.push_back(100.0 * r.validation->map20);
      c.map5.push_back(100.0 * r.validation->map5);
      c.f_score.push_back(100.0 * r.validation->f_score);
    }
  });
  return c;
}

namespace {

LineChart loss_chart(const TrainingCurves& c) {
  LineChart chart;
  chart.title = "training loss";
  chart.x_label = "step";
  chart.y_label = "loss (sum over stages)";
  chart.y_from_zero = true;
  chart.series.push_back({"loss per step", c.steps, c.loss, cv::Scalar(235, 200, 160), 1, false});
  chart.series.push_back({"loss, moving average of " + std::to_string(c.window), c.steps,
                          c.loss_average, cv::Scalar(170, 70, 20), 2, false});
  if (c.geometry_on)
    chart.series.push_back({"geometry term, moving average", c.steps, c.geo_average,
                            cv::Scalar(20, 120, 230), 2, false});
  return chart;
}

LineChart validation_chart(const TrainingCurves& c) {
  const std::vector<double>& x = c.validated_after;
  LineChart chart;
  chart.title = "validation (no RANSAC)";
  chart.x_label = "steps trained";
  chart.y_label = "percent";
  chart.y_from_zero = true;
  chart.series.push_back({"mAP@20 (score)", x, c.map20, cv::Scalar(40, 160, 40), 2, true});
  chart.series.push_back({"mAP@5", x, c.map5, cv::Scalar(150, 60, 150), 2, true});
  chart.series.push_back({"inlier F-score", x, c.f_score, cv::Scalar(60, 60, 200), 2, true});
  return chart;
}

}  // namespace

void write_training_plot(const std::string& log_path, int stages, const std::string& path) {
  const TrainingCurves curves = read_training_curves(log_path, stages);
  const int panel_width = 640, height = 440;
  cv::Mat canvas(height, 2 * panel_width, CV_8UC3, cv::Scalar(255, 255, 255));
  draw_line_chart(canvas, cv::Rect(0, 0, panel_width, height), loss_chart(curves));
  draw_line_chart(canvas, cv::Rect(panel_width, 0, panel_width, height), validation_chart(curves));
  std::vector<unsigned char> png;
  OANET_CHECK(cv::imencode(".png", canvas, png), "encoding the training plot for ", path,
              " failed");
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()),
                                               png.size()));
}

}  // namespace oanet
