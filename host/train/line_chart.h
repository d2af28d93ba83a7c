// A small line-chart renderer on OpenCV images, enough for readable training curves: a framed plot
// area with "nice" ticks and tick labels on both axes, axis labels, a title, one polyline (or
// markers) per series and a legend box.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace oanet {

struct ChartSeries {
  std::string name;       // legend entry
  std::vector<double> x;  // same length as y; non-finite points are left out
  std::vector<double> y;
  cv::Scalar color;       // BGR
  int thickness = 2;
  bool markers = false;   // draw a dot at every point as well
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<ChartSeries> series;
  bool y_from_zero = false;  // include 0 in the y range (fractions, losses)
  bool legend_low = false;   // the legend in the lower right corner, not the upper
};

// Draws |chart| into |area| of |canvas| (CV_8UC3, white background expected).
void draw_line_chart(cv::Mat& canvas, const cv::Rect& area, const LineChart& chart);

// Up to about |count| round tick values covering [lo, hi] (1, 2 or 5 × 10^k steps).
std::vector<double> nice_ticks(double lo, double hi, int count);

}  // namespace oanet
