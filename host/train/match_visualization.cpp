#include "host/train/match_visualization.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/atomic_file.h"
#include "base/error.h"

namespace oanet {
namespace {

const cv::Scalar kInlier(40, 170, 40);   // BGR green
const cv::Scalar kOutlier(40, 40, 220);  // BGR red
constexpr int kPanelWidth = 560;          // each image is fitted into a panel of this size
constexpr int kPanelHeight = 420;
constexpr int kGap = 24;
constexpr int kTitleHeight = 34;

struct Layout {
  double scale1 = 1, scale2 = 1;  // image pixels → canvas pixels, per image
  cv::Size image1, image2;        // in image pixels
};

double fit_scale(const cv::Size& image) {
  return std::min(kPanelWidth / static_cast<double>(image.width),
                  kPanelHeight / static_cast<double>(image.height));
}

// Image sizes: twice the principal point (the principal point is near the centre), grown to hold
// every keypoint.
cv::Size image_size(double cx, double cy, const std::vector<cv::Point2d>& points) {
  double w = 2 * cx + 1, h = 2 * cy + 1;
  for (const cv::Point2d& p : points) w = std::max(w, p.x + 1), h = std::max(h, p.y + 1);
  return {static_cast<int>(std::ceil(w)), static_cast<int>(std::ceil(h))};
}

void draw_row(cv::Mat& canvas, int top, const Layout& layout, const std::vector<cv::Point2d>& p1,
              const std::vector<cv::Point2d>& p2, const std::vector<bool>& inlier,
              const std::vector<bool>& shown, const std::string& caption) {
  const cv::Point origin1(0, top + kTitleHeight);
  const cv::Point origin2(kPanelWidth + kGap, top + kTitleHeight);
  auto to_canvas = [](const cv::Point2d& p, const cv::Point& origin, double scale) {
    return cv::Point(origin.x + static_cast<int>(std::lround(p.x * scale)),
                     origin.y + static_cast<int>(std::lround(p.y * scale)));
  };
  const cv::Scalar frame(200, 200, 200), fill(245, 245, 245);
  auto draw_frame = [&](const cv::Point& origin, const cv::Size& size, double scale) {
    const cv::Rect r(origin.x, origin.y, static_cast<int>(size.width * scale),
                     static_cast<int>(size.height * scale));
    cv::rectangle(canvas, r, fill, cv::FILLED);
    cv::rectangle(canvas, r, frame, 1);
  };
  draw_frame(origin1, layout.image1, layout.scale1);
  draw_frame(origin2, layout.image2, layout.scale2);
  // Outliers first so that the inliers stay visible on top.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < p1.size(); ++i) {
      if (!shown[i] || inlier[i] != (pass == 1)) continue;
      const cv::Scalar color = inlier[i] ? kInlier : kOutlier;
      const cv::Point a = to_canvas(p1[i], origin1, layout.scale1);
      const cv::Point b = to_canvas(p2[i], origin2, layout.scale2);
      cv::line(canvas, a, b, color, 1, cv::LINE_AA);
      cv::circle(canvas, a, 2, color, cv::FILLED, cv::LINE_AA);
      cv::circle(canvas, b, 2, color, cv::FILLED, cv::LINE_AA);
    }
  }
  cv::putText(canvas, caption, cv::Point(8, top + 22), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

std::string caption(const char* what, const std::vector<bool>& inlier,
                    const std::vector<bool>& shown) {
  std::size_t total = 0, good = 0;
  for (std::size_t i = 0; i < shown.size(); ++i) total += shown[i], good += shown[i] && inlier[i];
  char text[200];
  std::snprintf(text, sizeof text, "%s: %zu matches, %zu inliers (green), %zu outliers (red)",
                what, total, good, total - good);
  return text;
}

}  // namespace

void write_match_visualization(const PairRecord& record, const std::vector<double>& logits,
                               double geod_th, const std::string& title, const std::string& path) {
  const auto n = static_cast<std::size_t>(record.points);
  OANET_CHECK(logits.size() == n, "match visualization: ", logits.size(), " logits for ", n,
              " correspondences");
  std::vector<cv::Point2d> p1(n), p2(n);
  std::vector<bool> inlier(n), kept(n), all(n, true);
  for (std::size_t i = 0; i < n; ++i) {
    const float* x = &record.xs[4 * i];  // (x1, y1, x2, y2) normalized: pixel = f·x + c
    p1[i] = {record.f1[0] * x[0] + record.cx1, record.f1[1] * x[1] + record.cy1};
    p2[i] = {record.f2[0] * x[2] + record.cx2, record.f2[1] * x[3] + record.cy2};
    inlier[i] = record.ys[i] < geod_th;
    kept[i] = logits[i] > 0;
  }
  Layout layout;
  layout.image1 = image_size(record.cx1, record.cy1, p1);
  layout.image2 = image_size(record.cx2, record.cy2, p2);
  layout.scale1 = fit_scale(layout.image1);
  layout.scale2 = fit_scale(layout.image2);
  const int row_height = kTitleHeight + kPanelHeight + kGap;

  cv::Mat canvas(kTitleHeight + 2 * row_height, 2 * kPanelWidth + kGap, CV_8UC3,
                 cv::Scalar(255, 255, 255));
  cv::putText(canvas, title, cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, 0.65,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  draw_row(canvas, kTitleHeight, layout, p1, p2, inlier, all,
           caption("all putative matches (ground truth)", inlier, all));
  draw_row(canvas, kTitleHeight + row_height, layout, p1, p2, inlier, kept,
           caption("kept by OANet (logit > 0)", inlier, kept));

  std::vector<unsigned char> png;
  OANET_CHECK(cv::imencode(".png", canvas, png), "encoding the match visualization for ", path,
              " failed");
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()),
                                               png.size()));
}

}  // namespace oanet
