#include "host/colmap/colmap_dump.h"

#include <map>
#include <memory>

#include "host/core/atomic_file.h"
#include "host/core/error.h"

namespace oanet {

std::vector<PairEntry> colmap_pair_entries(const Reconstruction& model,
                                           const std::vector<SelectedPair>& pairs) {
  std::vector<PairEntry> entries;
  entries.reserve(pairs.size());
  for (const SelectedPair& p : pairs) {
    const ColmapImage& a = model.images.at(p.image0);
    const ColmapImage& b = model.images.at(p.image1);
    const RelativePose pose = relative_pose(a, b);
    PairEntry e;
    e.image0 = a.name;
    e.image1 = b.name;
    e.K0 = intrinsics_matrix(camera_of(model, a));
    e.K1 = intrinsics_matrix(camera_of(model, b));
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) e.R[static_cast<std::size_t>(r * 3 + c)] = pose.R(r, c);
      e.t[static_cast<std::size_t>(r)] = pose.t[r];
    }
    e.line = static_cast<int>(entries.size()) + 1;
    entries.push_back(e);
  }
  return entries;
}

KeypointTransform undistort_keypoints(const Reconstruction& model) {
  auto cameras = std::make_shared<std::map<std::string, const Camera*>>();
  for (const auto& [id, image] : model.images) (*cameras)[image.name] = &camera_of(model, image);
  const std::string source = model.source;
  return
      [cameras, source](const std::string& name, cv::Size size, std::vector<cv::Point2f>& points) {
        const auto it = cameras->find(name);
        OANET_CHECK(it != cameras->end(), source, ": no registered image is named '", name, "'");
        const Camera& c = *it->second;
        OANET_CHECK(size.width == c.width && size.height == c.height, "image '", name, "' is ",
                    size.width, "x", size.height, " but its camera in ", source, " is ", c.width,
                    "x", c.height, ": pass --images the folder of the images COLMAP reconstructed");
        if (!has_distortion(c)) return;
        for (std::size_t k = 0; k < points.size(); ++k) {
          try {
            const Eigen::Vector2d u = undistort_pixel(c, {points[k].x, points[k].y});
            points[k] = cv::Point2f(static_cast<float>(u.x()), static_cast<float>(u.y()));
          } catch (const Error& e) {
            throw Error("image '" + name + "', keypoint " + std::to_string(k) + ": " + e.what());
          }
        }
      };
}

ColmapDumpSummary write_colmap_dataset(
    const Reconstruction& model, const PairSelectionOptions& selection,
    const std::string& images_dir, const std::string& output, const std::string& pairs_path,
    const SiftOptions& sift, const std::function<void(std::int64_t, std::int64_t)>& progress) {
  const std::vector<SelectedPair> pairs = select_pairs(model, selection);
  if (pairs.empty()) {
    PairSelectionOptions any;
    any.min_shared_points = 1;
    any.max_rotation_deg = 180;
    throw Error(model.source + ": no pair of its " + std::to_string(model.images.size()) +
                " images passes the pair selection (" +
                std::to_string(select_pairs(model, any).size()) +
                " pairs share a 3-D point): lower the minimum of shared points or widen the "
                "rotation or overlap range");
  }
  const std::vector<PairEntry> entries = colmap_pair_entries(model, pairs);
  std::string text;
  for (const PairEntry& e : entries) text += format_pair_line(e);
  write_file_atomically(pairs_path, text);
  ColmapDumpSummary summary;
  summary.pairs = static_cast<std::int64_t>(entries.size());
  summary.dump = write_real_dataset(entries, pairs_path, images_dir, output, sift, progress,
                                    undistort_keypoints(model));
  return summary;
}

}  // namespace oanet
