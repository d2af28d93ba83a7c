// The PNG of the logit-threshold curve, and where a line chart puts its legend.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "host/train/line_chart.h"
#include "host/train/threshold_curve_plot.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

// Rows of |canvas| with a run of 40 pixels of the legend frame's grey: its top and bottom edges
// (anti-aliased text has no such runs).
std::vector<int> legend_rows(const cv::Mat& canvas) {
  std::vector<int> rows;
  for (int y = 0; y < canvas.rows; ++y) {
    int run = 0;
    for (int x = 0; x < canvas.cols && run < 40; ++x)
      run = canvas.at<cv::Vec3b>(y, x) == cv::Vec3b(160, 160, 160) ? run + 1 : 0;
    if (run == 40) rows.push_back(y);
  }
  return rows;
}

TEST(LineChart, LegendLowMovesTheLegendToTheLowerCorner) {
  LineChart chart;
  chart.series.push_back({"a", {0, 1}, {0, 1}, cv::Scalar(0, 0, 255), 2, false});
  for (const bool low : {false, true}) {
    chart.legend_low = low;
    cv::Mat canvas(300, 400, CV_8UC3, cv::Scalar(255, 255, 255));
    draw_line_chart(canvas, cv::Rect(0, 0, 400, 300), chart);
    const std::vector<int> rows = legend_rows(canvas);
    ASSERT_EQ(rows.size(), 2u);
    if (low)
      EXPECT_GT(rows.front(), 150) << "legend rows " << rows.front() << "-" << rows.back();
    else
      EXPECT_LT(rows.back(), 150) << "legend rows " << rows.front() << "-" << rows.back();
  }
}

TEST(ThresholdCurvePlot, WritesBothPanelsAsOnePngAndRefusesAnEmptyCurve) {
  std::vector<ThresholdPoint> curve(3);
  for (int k = 0; k < 3; ++k) {
    curve[k].threshold = k - 1;
    curve[k].precision = 0.5 + 0.1 * k;
    curve[k].recall = 0.9 - 0.2 * k;
    curve[k].ransac.map20 = 0.8;
  }
  const test::TempPath png(".png");
  write_threshold_curve_plot(curve, "val.h5", png.str());
  const cv::Mat image = cv::imread(png.str());
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1280);
  EXPECT_EQ(image.rows, 440);
  test::expect_error_naming([&] { write_threshold_curve_plot({}, "val.h5", png.str()); },
                            {png.str(), "no point"});
}

}  // namespace
}  // namespace oanet
