// One matched pair of a COLMAP database as the match pipeline takes it (host/match): every
// keypoint of both images converted from COLMAP's pixels to the project's and undistorted by its
// camera (camera_model.h), so that normalizing by the camera's pinhole K gives true normalized
// coordinates; COLMAP's matches as the putative ones; and, where the model needs them, each
// match's ratio and mutual flag recomputed from the database's descriptors by the published
// dump's definitions (host/data/sift_matching.h: match_side_channels).
#pragma once
#include <cstdint>
#include <deque>
#include <map>
#include <string>

#include "host/colmap/colmap_database.h"
#include "host/match/intrinsics.h"
#include "host/match/putative_matches.h"

namespace oanet {

struct DatabasePair {
  std::int64_t image_id1 = 0, image_id2 = 0;  // the database's order (id1 < id2)
  PutativeMatches putative;  // keypoints of image id1 (0) and id2 (1); ratio/mutual if asked
  CameraPair cameras;        // the pinhole K of each camera (project pixels)
  bool calibrated = false;   // both cameras have a focal length prior (COLMAP's rule for E)
  std::string where;         // names the database and both images, for errors
};

class DatabasePairReader {
 public:
  // |side_channels|: also compute ratio and mutual (every image of a pair needs descriptors).
  DatabasePairReader(const ColmapDatabase& db, bool side_channels);
  DatabasePair read(const MatchedPair& pair);

 private:
  struct ImageFeatures {
    std::vector<cv::Point2f> points;  // undistorted, project pixels
    cv::Mat descriptors;              // empty without side channels
  };
  const ImageFeatures& features(std::int64_t image_id);

  const ColmapDatabase& db_;
  bool side_channels_;
  // Pairs come in pair_id order (one image with every later one), so a few images cover them.
  std::map<std::int64_t, ImageFeatures> cache_;
  std::deque<std::int64_t> order_;
};

// Refuses (oanet::Error naming the database, the image and what to do) when a pair's image has
// no descriptors row and the model needs its ratio or mutual (|what| says which).
void check_descriptors_for_side_channels(const ColmapDatabase& db,
                                         const std::vector<MatchedPair>& pairs,
                                         const std::string& what);

}  // namespace oanet
