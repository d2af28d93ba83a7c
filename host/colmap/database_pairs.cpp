#include "host/colmap/database_pairs.h"

#include <set>

#include "host/core/error.h"
#include "host/data/sift_matching.h"

namespace oanet {
namespace {

constexpr std::size_t kCachedImages = 16;

}  // namespace

DatabasePairReader::DatabasePairReader(const ColmapDatabase& db, bool side_channels)
    : db_(db), side_channels_(side_channels) {}

const DatabasePairReader::ImageFeatures& DatabasePairReader::features(std::int64_t image_id) {
  const auto it = cache_.find(image_id);
  if (it != cache_.end()) return it->second;
  if (order_.size() == kCachedImages) {
    cache_.erase(order_.front());
    order_.pop_front();
  }
  const DatabaseImage& image = db_.image(image_id);
  const Camera& camera = db_.camera_of(image_id).camera;
  ImageFeatures f;
  f.points = db_.keypoints(image_id);
  for (cv::Point2f& p : f.points) {
    try {
      const Eigen::Vector2d u =
          undistort_pixel(camera, {colmap_to_project_pixel(p.x), colmap_to_project_pixel(p.y)});
      p = {static_cast<float>(u.x()), static_cast<float>(u.y())};
    } catch (const Error& e) {
      throw Error(detail::concat("database '", db_.path(), "', image '", image.name, "' (",
                                 image_id, "), camera ", image.camera_id, ": ", e.what()));
    }
  }
  if (side_channels_) {
    std::optional<cv::Mat> d = db_.descriptors(image_id);
    OANET_CHECK(d, "database '", db_.path(), "', image '", image.name, "' (", image_id,
                "): no descriptors");
    f.descriptors = std::move(*d);
  }
  order_.push_back(image_id);
  return cache_.emplace(image_id, std::move(f)).first->second;
}

DatabasePair DatabasePairReader::read(const MatchedPair& pair) {
  DatabasePair out;
  out.image_id1 = pair.image_id1;
  out.image_id2 = pair.image_id2;
  out.where = detail::concat("database '", db_.path(), "', images '",
                             db_.image(pair.image_id1).name, "' (", pair.image_id1, ") and '",
                             db_.image(pair.image_id2).name, "' (", pair.image_id2, ")");
  const DatabaseCamera& c1 = db_.camera_of(pair.image_id1);
  const DatabaseCamera& c2 = db_.camera_of(pair.image_id2);
  out.cameras.K0 = intrinsics_matrix(c1.camera);
  out.cameras.K1 = intrinsics_matrix(c2.camera);
  out.calibrated = c1.prior_focal_length && c2.prior_focal_length;

  const FeatureMatches matches = db_.matches(pair.image_id1, pair.image_id2);
  // Copies (the descriptors shared, not copied): reading the second image may evict the first.
  const ImageFeatures first = features(pair.image_id1);
  const ImageFeatures second = features(pair.image_id2);
  PutativeMatches& p = out.putative;
  p.keypoints0 = first.points;
  p.keypoints1 = second.points;
  std::vector<std::array<int, 2>> indices;
  indices.reserve(matches.size());
  for (const auto& m : matches) {
    p.index0.push_back(static_cast<int>(m[0]));
    p.index1.push_back(static_cast<int>(m[1]));
    indices.push_back({static_cast<int>(m[0]), static_cast<int>(m[1])});
  }
  if (side_channels_ && !matches.empty()) {
    OANET_CHECK(second.descriptors.rows >= 2, out.where, ": image ", pair.image_id2, " has ",
                second.descriptors.rows, " keypoints, the ratio needs at least 2");
    MatchSideChannels s = match_side_channels(first.descriptors, second.descriptors, indices);
    p.ratio = std::move(s.ratio);
    p.mutual = std::move(s.mutual);
  }
  return out;
}

void check_descriptors_for_side_channels(const ColmapDatabase& db,
                                         const std::vector<MatchedPair>& pairs,
                                         const std::string& what) {
  std::set<std::int64_t> checked;
  for (const MatchedPair& pair : pairs)
    for (const std::int64_t id : {pair.image_id1, pair.image_id2}) {
      if (!checked.insert(id).second) continue;
      OANET_CHECK(db.has_descriptors(id), "database '", db.path(), "': image '", db.image(id).name,
                  "' (image_id ", id,
                  ") has no descriptors, and the model "
                  "needs ",
                  what,
                  " of every match, which are computed from the SIFT "
                  "descriptors: extract the features with colmap feature_extractor (which "
                  "stores them), or verify with a model trained without these side channels "
                  "(use_ratio and use_mutual 0 or 1)");
    }
}

}  // namespace oanet
