#include "host/data/real_pair_dump.h"

#include <cmath>
#include <filesystem>
#include <map>

#include "base/error.h"
#include "host/data/dump_file.h"
#include "host/data/pose_labels.h"

namespace oanet {

void normalize_point(const std::array<double, 9>& K, double u, double v, double& x, double& y) {
  y = (v - K[5]) / K[4];
  x = (u - K[2] - K[1] * y) / K[0];
}

PairRecord make_real_pair(const PairEntry& e, const ImageFeatures& image0,
                          const ImageFeatures& image1, const std::string& pairs_path) {
  const double baseline = std::sqrt(e.t[0] * e.t[0] + e.t[1] * e.t[1] + e.t[2] * e.t[2]);
  OANET_CHECK(baseline > kMinBaseline, pairs_path, ", line ", e.line, ": the translation of ",
              "T_0to1 has length ", baseline, " (no epipolar geometry without a baseline)");
  OANET_CHECK(static_cast<std::int64_t>(image0.points.size()) >= kMinCorrespondences, pairs_path,
              ", line ", e.line, ": ", e.image0, " has only ", image0.points.size(),
              " keypoints, at least ", kMinCorrespondences, " are needed");
  const NearestMatches m = match_nearest(image0, image1);
  PairRecord r;
  r.points = static_cast<std::int64_t>(m.nearest.size());
  r.xs.reserve(static_cast<std::size_t>(r.points) * 4);
  for (std::size_t i = 0; i < m.nearest.size(); ++i) {
    const cv::Point2f p1 = image0.points[i];
    const cv::Point2f p2 = image1.points[static_cast<std::size_t>(m.nearest[i])];
    double x1, y1, x2, y2;
    normalize_point(e.K0, p1.x, p1.y, x1, y1);
    normalize_point(e.K1, p2.x, p2.y, x2, y2);
    r.xs.insert(r.xs.end(), {static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2),
                             static_cast<float>(y2)});
  }
  r.ratios = m.ratio;
  r.mutuals = m.mutual;
  const std::array<double, 3> t = {e.t[0] / baseline, e.t[1] / baseline, e.t[2] / baseline};
  for (int i = 0; i < 9; ++i) r.R[i] = static_cast<float>(e.R[i]);
  for (int i = 0; i < 3; ++i) r.t[i] = static_cast<float>(t[i]);
  r.ys.resize(m.nearest.size());
  episym_labels(r.xs.data(), r.points, unit_essential(e.R, t), r.ys.data());
  r.cx1 = static_cast<float>(e.K0[2]);
  r.cy1 = static_cast<float>(e.K0[5]);
  r.cx2 = static_cast<float>(e.K1[2]);
  r.cy2 = static_cast<float>(e.K1[5]);
  r.f1 = {static_cast<float>(e.K0[0]), static_cast<float>(e.K0[4])};
  r.f2 = {static_cast<float>(e.K1[0]), static_cast<float>(e.K1[4])};
  return r;
}

DumpSummary write_real_dataset(const std::vector<PairEntry>& pairs, const std::string& pairs_path,
                               const std::string& images_dir, const std::string& output,
                               const SiftOptions& sift,
                               const std::function<void(std::int64_t, std::int64_t)>& progress,
                               const KeypointTransform& transform) {
  std::map<std::string, ImageFeatures> cache;
  auto features = [&](const std::string& name) -> const ImageFeatures& {
    auto it = cache.find(name);
    if (it != cache.end()) return it->second;
    const std::string path = (std::filesystem::path(images_dir) / name).string();
    const cv::Mat image = load_image(path, sift.max_pixels);
    ImageFeatures f = extract_sift(image, sift, path);
    if (transform) transform(name, image.size(), f.points);
    return cache.emplace(name, std::move(f)).first->second;
  };
  DumpSummary summary;
  DumpWriter writer(output);
  const auto total = static_cast<std::int64_t>(pairs.size());
  for (std::int64_t i = 0; i < total; ++i) {
    const PairEntry& e = pairs[static_cast<std::size_t>(i)];
    const double baseline = std::sqrt(e.t[0] * e.t[0] + e.t[1] * e.t[1] + e.t[2] * e.t[2]);
    if (baseline <= kMinBaseline) {
      summary.skipped.push_back(pairs_path + ", line " + std::to_string(e.line) + ": " + e.image0 +
                                " " + e.image1 + " has no baseline");
    } else {
      const ImageFeatures* f0 = nullptr;
      const ImageFeatures* f1 = nullptr;
      try {
        f0 = &features(e.image0);  // in order: errors name image 0 first
        f1 = &features(e.image1);
      } catch (const Error& error) {
        throw Error(pairs_path + ", line " + std::to_string(e.line) + ": " + error.what());
      }
      writer.append(make_real_pair(e, *f0, *f1, pairs_path));
      ++summary.written;
    }
    if (progress) progress(i + 1, total);
  }
  OANET_CHECK(summary.written > 0, pairs_path, ": every pair has a zero baseline; nothing written");
  writer.commit();
  return summary;
}

}  // namespace oanet
