#include "host/match/match_drawing.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/atomic_file.h"
#include "base/error.h"

namespace oanet {
namespace {

double drawing_scale(const cv::Size& size0, const cv::Size& size1, const DrawOptions& options) {
  const int width = size0.width + kDrawingGap + size1.width;
  return std::min(1.0, static_cast<double>(options.max_width) / width);
}

int scaled(int v, double s) { return std::max(1, static_cast<int>(std::lround(v * s))); }

// Red (0) → yellow (0.5) → green (1), BGR.
cv::Scalar weight_colour(double w) {
  w = std::clamp(w, 0.0, 1.0);
  return cv::Scalar(0, 255 * std::min(1.0, 2 * w), 255 * std::min(1.0, 2 * (1 - w)));
}

cv::Point to_canvas(const cv::Point2f& p, double s, int x_offset) {
  // Pixel centres: a pixel at x covers [x − 0.5, x + 0.5), scaled about that rule.
  return cv::Point(x_offset + static_cast<int>(std::lround((p.x + 0.5) * s - 0.5)),
                   static_cast<int>(std::lround((p.y + 0.5) * s - 0.5)));
}

// Top left: how many kept matches there are and how many are drawn.
void draw_legend(cv::Mat& canvas, const DrawingSummary& summary, int max_lines) {
  std::string text = std::to_string(summary.kept) + " kept matches";
  if (summary.left_out() > 0)
    text = std::to_string(summary.drawn) + " of " + text + " drawn, " +
           std::to_string(summary.left_out()) + " left out (--draw-max " +
           std::to_string(max_lines) + ")";
  const double scale = 0.5;
  int baseline = 0;
  const cv::Size box = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  const cv::Rect area(0, 0, std::min(canvas.cols, box.width + 8),
                      std::min(canvas.rows, box.height + baseline + 8));
  cv::Mat back = canvas(area);
  cv::addWeighted(back, 0.25, cv::Mat(back.size(), back.type(), cv::Scalar(255, 255, 255)), 0.75,
                  0, back);
  cv::putText(canvas, text, cv::Point(4, 4 + box.height), cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

std::vector<std::size_t> lines_to_draw(const MatchResult& r, const cv::Size& size0,
                                       int max_lines) {
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < r.used.size(); ++k)
    if (r.inlier[k]) kept.push_back(k);
  const auto limit = static_cast<std::size_t>(std::max(0, max_lines));
  if (kept.size() <= limit) return kept;
  const int w = std::max(1, size0.width), h = std::max(1, size0.height);
  const int cols = std::max(1, static_cast<int>(std::lround(std::sqrt(limit * double(w) / h))));
  const int rows = std::max(1, static_cast<int>((limit + cols - 1) / cols));
  std::vector<std::vector<std::size_t>> cells(static_cast<std::size_t>(cols * rows));
  for (const std::size_t k : kept) {
    const auto m = static_cast<std::size_t>(r.used[k]);
    const cv::Point2f p = r.putative.keypoints0[static_cast<std::size_t>(r.putative.index0[m])];
    const int cx = std::clamp(static_cast<int>((p.x + 0.5f) / w * cols), 0, cols - 1);
    const int cy = std::clamp(static_cast<int>((p.y + 0.5f) / h * rows), 0, rows - 1);
    cells[static_cast<std::size_t>(cy * cols + cx)].push_back(k);
  }
  auto heavier = [&](std::size_t a, std::size_t b) {
    return r.weights[a] != r.weights[b] ? r.weights[a] > r.weights[b] : a < b;
  };
  for (auto& cell : cells) std::sort(cell.begin(), cell.end(), heavier);
  std::vector<std::size_t> chosen;
  for (std::size_t rank = 0; chosen.size() < limit; ++rank) {
    std::vector<std::size_t> round;
    for (const auto& cell : cells)
      if (rank < cell.size()) round.push_back(cell[rank]);
    std::sort(round.begin(), round.end(), heavier);
    round.resize(std::min(round.size(), limit - chosen.size()));
    chosen.insert(chosen.end(), round.begin(), round.end());
  }
  return chosen;
}

cv::Size match_drawing_size(const cv::Size& size0, const cv::Size& size1,
                            const DrawOptions& options) {
  const double s = drawing_scale(size0, size1, options);
  return {scaled(size0.width, s) + scaled(kDrawingGap, s) + scaled(size1.width, s),
          std::max(scaled(size0.height, s), scaled(size1.height, s))};
}

DrawingSummary write_match_drawing(const cv::Mat& image0, const cv::Mat& image1,
                                   const MatchResult& r, const DrawOptions& options,
                                   const std::string& path) {
  OANET_CHECK(options.max_width >= 64, "--draw: the picture width limit ", options.max_width,
              " is below 64 pixels");
  const double s = drawing_scale(image0.size(), image1.size(), options);
  const cv::Size total = match_drawing_size(image0.size(), image1.size(), options);
  cv::Mat canvas(total, CV_8UC3, cv::Scalar(255, 255, 255));
  const int x1 = scaled(image0.cols, s) + scaled(kDrawingGap, s);
  cv::Mat small0, small1;
  cv::resize(image0, small0, cv::Size(scaled(image0.cols, s), scaled(image0.rows, s)), 0, 0,
             cv::INTER_AREA);
  cv::resize(image1, small1, cv::Size(scaled(image1.cols, s), scaled(image1.rows, s)), 0, 0,
             cv::INTER_AREA);
  small0.copyTo(canvas(cv::Rect(0, 0, small0.cols, small0.rows)));
  small1.copyTo(canvas(cv::Rect(x1, 0, small1.cols, small1.rows)));

  auto endpoints = [&](std::size_t k) {
    const auto m = static_cast<std::size_t>(r.used[k]);
    return std::pair(
        to_canvas(r.putative.keypoints0[static_cast<std::size_t>(r.putative.index0[m])], s, 0),
        to_canvas(r.putative.keypoints1[static_cast<std::size_t>(r.putative.index1[m])], s, x1));
  };
  if (options.rejected) {
    cv::Mat faint = canvas.clone();
    for (std::size_t k = 0; k < r.used.size(); ++k) {
      if (r.inlier[k]) continue;
      const auto [a, b] = endpoints(k);
      cv::line(faint, a, b, cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
    }
    cv::addWeighted(faint, 0.35, canvas, 0.65, 0, canvas);
  }
  // Low weights first, so that the most confident matches end on top.
  std::vector<std::size_t> drawn = lines_to_draw(r, image0.size(), options.max_lines);
  std::sort(drawn.begin(), drawn.end(),
            [&](std::size_t a, std::size_t b) { return r.weights[a] < r.weights[b]; });
  for (const std::size_t k : drawn) {
    const auto [a, b] = endpoints(k);
    const cv::Scalar colour = weight_colour(r.weights[k]);
    cv::line(canvas, a, b, colour, 1, cv::LINE_AA);
    cv::circle(canvas, a, 2, colour, cv::FILLED, cv::LINE_AA);
    cv::circle(canvas, b, 2, colour, cv::FILLED, cv::LINE_AA);
  }
  const DrawingSummary summary{static_cast<std::size_t>(r.inliers()), drawn.size()};
  draw_legend(canvas, summary, options.max_lines);
  std::vector<unsigned char> png;
  // Photographs compress poorly: the smallest file is worth the extra milliseconds.
  OANET_CHECK(cv::imencode(".png", canvas, png, {cv::IMWRITE_PNG_COMPRESSION, 9}),
              "encoding the match picture for ", path, " failed");
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()),
                                               png.size()));
  return summary;
}

}  // namespace oanet
