#include "host/train/line_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace oanet {
namespace {

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.45;
constexpr double kLabelScale = 0.55;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // A usable, non-empty range even for no data or a single value.
  void settle() {
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) lo -= 0.5, hi += 0.5;
  }
};

std::string tick_text(double value, double step) {
  char buffer[32];
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(value) >= 1e5 || (value != 0 && std::abs(value) < 1e-3))
    std::snprintf(buffer, sizeof buffer, "%.1e", value);
  else
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

void put_text(cv::Mat& canvas, const std::string& text, cv::Point anchor, double scale,
              double align_x, double align_y) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  const cv::Point origin(anchor.x - static_cast<int>(align_x * size.width),
                         anchor.y + static_cast<int>(align_y * size.height));
  cv::putText(canvas, text, origin, kFont, scale, kBlack, 1, cv::LINE_AA);
}

// The y label, written bottom to top along the left edge.
void put_vertical_text(cv::Mat& canvas, const std::string& text, cv::Point center, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat strip(size.height + baseline + 4, size.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(strip, text, cv::Point(2, size.height + 2), kFont, scale, kBlack, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect target(center.x - rotated.cols / 2, center.y - rotated.rows / 2, rotated.cols,
                        rotated.rows);
  const cv::Rect clipped = target & cv::Rect(0, 0, canvas.cols, canvas.rows);
  rotated(cv::Rect(clipped.x - target.x, clipped.y - target.y, clipped.width, clipped.height))
      .copyTo(canvas(clipped));
}

void draw_legend(cv::Mat& canvas, const cv::Rect& plot, const std::vector<ChartSeries>& series,
                 bool low) {
  int width = 0;
  for (const ChartSeries& s : series) {
    int baseline = 0;
    width = std::max(width, cv::getTextSize(s.name, kFont, kTickScale, 1, &baseline).width);
  }
  const int row = 20;
  const int height = row * static_cast<int>(series.size()) + 8;
  const cv::Rect box(plot.x + plot.width - width - 52,
                     low ? plot.y + plot.height - height - 8 : plot.y + 8, width + 44, height);
  cv::rectangle(canvas, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(canvas, box, cv::Scalar(160, 160, 160), 1);
  for (std::size_t i = 0; i < series.size(); ++i) {
    const int y = box.y + 14 + row * static_cast<int>(i);
    cv::line(canvas, {box.x + 6, y}, {box.x + 30, y}, series[i].color, 2, cv::LINE_AA);
    if (series[i].markers) cv::circle(canvas, {box.x + 18, y}, 3, series[i].color, cv::FILLED);
    put_text(canvas, series[i].name, {box.x + 36, y}, kTickScale, 0.0, 0.5);
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int count) {
  const double raw = (hi - lo) / std::max(1, count);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

void draw_line_chart(cv::Mat& canvas, const cv::Rect& area, const LineChart& chart) {
  // Margins for tick labels and axis labels: left, top, right, bottom.
  const cv::Rect plot(area.x + 80, area.y + 40, area.width - 100, area.height - 95);
  Range xr, yr;
  for (const ChartSeries& s : chart.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xr.add(s.x[i]);
      yr.add(s.y[i]);
    }
  }
  if (chart.y_from_zero) yr.add(0.0);
  xr.settle();
  yr.settle();
  const double pad = 0.05 * (yr.hi - yr.lo);
  yr.hi += pad;
  if (!chart.y_from_zero || yr.lo < 0) yr.lo -= pad;

  auto to_pixel = [&](double x, double y) {
    return cv::Point2d(plot.x + (x - xr.lo) / (xr.hi - xr.lo) * plot.width,
                       plot.y + plot.height - (y - yr.lo) / (yr.hi - yr.lo) * plot.height);
  };

  const std::vector<double> xt = nice_ticks(xr.lo, xr.hi, 6), yt = nice_ticks(yr.lo, yr.hi, 6);
  const double x_step = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double y_step = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double t : xt) {
    const int px = static_cast<int>(std::lround(to_pixel(t, yr.lo).x));
    cv::line(canvas, {px, plot.y}, {px, plot.y + plot.height}, kGrid, 1);
    cv::line(canvas, {px, plot.y + plot.height}, {px, plot.y + plot.height + 5}, kBlack, 1);
    put_text(canvas, tick_text(t, x_step), {px, plot.y + plot.height + 10}, kTickScale, 0.5, 1.0);
  }
  for (double t : yt) {
    const int py = static_cast<int>(std::lround(to_pixel(xr.lo, t).y));
    cv::line(canvas, {plot.x, py}, {plot.x + plot.width, py}, kGrid, 1);
    cv::line(canvas, {plot.x - 5, py}, {plot.x, py}, kBlack, 1);
    put_text(canvas, tick_text(t, y_step), {plot.x - 8, py}, kTickScale, 1.0, 0.5);
  }

  cv::Mat clip = canvas(plot);  // series are clipped to the plot area
  for (const ChartSeries& s : chart.series) {
    std::vector<cv::Point> points;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const cv::Point2d p = to_pixel(s.x[i], s.y[i]);
      points.emplace_back(static_cast<int>(std::lround(p.x)) - plot.x,
                          static_cast<int>(std::lround(p.y)) - plot.y);
    }
    if (points.size() > 1)
      cv::polylines(clip, points, false, s.color, s.thickness, cv::LINE_AA);
    if (s.markers || points.size() == 1)
      for (const cv::Point& p : points) cv::circle(clip, p, 4, s.color, cv::FILLED, cv::LINE_AA);
  }
  cv::rectangle(canvas, plot, kBlack, 1);

  put_text(canvas, chart.title, {plot.x + plot.width / 2, area.y + 12}, 0.65, 0.5, 1.0);
  put_text(canvas, chart.x_label, {plot.x + plot.width / 2, plot.y + plot.height + 34},
           kLabelScale, 0.5, 1.0);
  put_vertical_text(canvas, chart.y_label, {area.x + 16, plot.y + plot.height / 2}, kLabelScale);
  if (!chart.series.empty()) draw_legend(canvas, plot, chart.series, chart.legend_low);
}

}  // namespace oanet
