#include "host/data/sift_matching.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.h"
#include "host/data/pixel_scaling.h"

namespace oanet {

cv::Mat load_image(const std::string& path, std::uint64_t max_pixels) {
  const ImageSize header = check_image_file(path, max_pixels);
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  OANET_CHECK(!image.empty(), "image '", path,
              "' cannot be decoded (corrupt, truncated or not an image format OpenCV reads)");
  if (header.width == 0)  // a format without a header check: its size once decoded
    check_pixel_count(
        {static_cast<std::uint64_t>(image.cols), static_cast<std::uint64_t>(image.rows)},
        max_pixels, path);
  return image;
}

ImageFeatures extract_sift(const cv::Mat& image, const SiftOptions& options,
                           const std::string& name) {
  cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(options.features, options.octave_layers, options.contrast_threshold);
  std::vector<cv::KeyPoint> keypoints;
  ImageFeatures f;
  const double s = downscale_factor(image.cols, image.rows, options.max_size);
  // The exact per-axis factors of the rounded size, so that the mapping is exact at the borders.
  double sx = 1, sy = 1;
  if (s < 1) {
    const cv::Size small(std::max(1, static_cast<int>(std::lround(image.cols * s))),
                         std::max(1, static_cast<int>(std::lround(image.rows * s))));
    cv::Mat smaller;
    cv::resize(image, smaller, small, 0, 0, cv::INTER_AREA);
    sift->detectAndCompute(smaller, cv::noArray(), keypoints, f.descriptors);
    sx = static_cast<double>(small.width) / image.cols;
    sy = static_cast<double>(small.height) / image.rows;
  } else {
    sift->detectAndCompute(image, cv::noArray(), keypoints, f.descriptors);
  }
  if (keypoints.size() < 2)
    throw TooFewMatches(detail::concat("image '", name, "': SIFT found ", keypoints.size(),
                                       " keypoints, at least 2 are needed to match (is the "
                                       "image blank?)"));
  f.points.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints)
    f.points.emplace_back(static_cast<float>(unscale_coordinate(k.pt.x, sx)),
                          static_cast<float>(unscale_coordinate(k.pt.y, sy)));
  return f;
}

NearestMatches match_nearest(const ImageFeatures& image1, const ImageFeatures& image2) {
  OANET_CHECK(image2.descriptors.rows >= 2, "matching needs at least 2 keypoints in image 2, got ",
              image2.descriptors.rows);
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> forward;  // N1 × 2
  matcher.knnMatch(image1.descriptors, image2.descriptors, forward, 2);
  std::vector<cv::DMatch> backward;  // N2
  matcher.match(image2.descriptors, image1.descriptors, backward);
  std::vector<int> back(static_cast<std::size_t>(image2.descriptors.rows), -1);
  for (const cv::DMatch& m : backward) back[static_cast<std::size_t>(m.queryIdx)] = m.trainIdx;

  NearestMatches out;
  const std::size_t n = forward.size();
  out.nearest.resize(n);
  out.ratio.resize(n);
  out.mutual.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const cv::DMatch& first = forward[i][0];
    const cv::DMatch& second = forward[i][1];
    out.nearest[i] = first.trainIdx;
    out.ratio[i] = nearest_ratio(first.distance, second.distance);
    out.mutual[i] =
        back[static_cast<std::size_t>(first.trainIdx)] == static_cast<int>(i) ? 1.f : 0.f;
  }
  return out;
}

MatchSideChannels match_side_channels(const cv::Mat& descriptors1, const cv::Mat& descriptors2,
                                      const std::vector<std::array<int, 2>>& matches) {
  OANET_CHECK(descriptors2.rows >= 2, "the ratio needs at least 2 keypoints in image 2, got ",
              descriptors2.rows);
  OANET_CHECK(descriptors1.cols == descriptors2.cols, "descriptors of ", descriptors1.cols,
              " and ", descriptors2.cols, " dimensions cannot be compared");
  cv::Mat d1, d2;
  descriptors1.convertTo(d1, CV_32F);
  descriptors2.convertTo(d2, CV_32F);
  // The matched rows of each image, once each.
  std::vector<int> rows1, rows2;
  for (const auto& [i, j] : matches) {
    OANET_CHECK(i >= 0 && i < d1.rows && j >= 0 && j < d2.rows, "match (", i, ", ", j,
                ") is beyond the ", d1.rows, " and ", d2.rows, " descriptors");
    rows1.push_back(i);
    rows2.push_back(j);
  }
  for (std::vector<int>* rows : {&rows1, &rows2}) {
    std::sort(rows->begin(), rows->end());
    rows->erase(std::unique(rows->begin(), rows->end()), rows->end());
  }
  const auto gather = [](const cv::Mat& d, const std::vector<int>& rows) {
    cv::Mat out(static_cast<int>(rows.size()), d.cols, d.type());
    for (std::size_t r = 0; r < rows.size(); ++r)
      d.row(rows[r]).copyTo(out.row(static_cast<int>(r)));
    return out;
  };
  const auto slot = [](const std::vector<int>& rows, int row) {
    return static_cast<std::size_t>(std::lower_bound(rows.begin(), rows.end(), row) - rows.begin());
  };
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> forward;  // per row of rows1: the 2 nearest in image 2
  std::vector<cv::DMatch> backward;              // per row of rows2: the nearest in image 1
  if (!matches.empty()) {
    matcher.knnMatch(gather(d1, rows1), d2, forward, 2);
    matcher.match(gather(d2, rows2), d1, backward);
  }
  MatchSideChannels out;
  out.ratio.reserve(matches.size());
  out.mutual.reserve(matches.size());
  for (const auto& [i, j] : matches) {
    const std::vector<cv::DMatch>& nearest = forward[slot(rows1, i)];
    const bool is_nearest = nearest[0].trainIdx == j;
    const float d = is_nearest ? nearest[0].distance
                               : static_cast<float>(cv::norm(d1.row(i), d2.row(j), cv::NORM_L2));
    out.ratio.push_back(nearest_ratio(d, is_nearest ? nearest[1].distance : nearest[0].distance));
    out.mutual.push_back(is_nearest && backward[slot(rows2, j)].trainIdx == i ? 1.f : 0.f);
  }
  return out;
}

}  // namespace oanet
