#include "host/match/putative_matches.h"

#include <cmath>

#include "base/error.h"

namespace oanet {
namespace {

void check_points(const std::vector<cv::Point2f>& points, const char* field,
                  const std::string& where) {
  for (std::size_t i = 0; i < points.size(); ++i)
    OANET_CHECK(std::isfinite(points[i].x) && std::isfinite(points[i].y), where, ", field ",
                field, ": point ", i, " is not finite");
}

void check_indices(const std::vector<int>& index, std::size_t count, const char* field,
                   const std::string& where) {
  for (std::size_t m = 0; m < index.size(); ++m)
    OANET_CHECK(index[m] >= 0 && static_cast<std::size_t>(index[m]) < count, where, ", field ",
                field, ": match ", m, " refers to keypoint ", index[m], " of ", count);
}

}  // namespace

PutativeMatches nearest_neighbour_matches(const ImageFeatures& image0,
                                          const ImageFeatures& image1) {
  const NearestMatches nearest = match_nearest(image0, image1);
  PutativeMatches m;
  m.keypoints0 = image0.points;
  m.keypoints1 = image1.points;
  m.index0.resize(nearest.nearest.size());
  for (std::size_t i = 0; i < m.index0.size(); ++i) m.index0[i] = static_cast<int>(i);
  m.index1 = nearest.nearest;
  m.ratio = nearest.ratio;
  m.mutual = nearest.mutual;
  return m;
}

void check_putative_matches(const PutativeMatches& m, const std::string& where) {
  OANET_CHECK(m.index1.size() == m.size(), where, ", field index1: ", m.index1.size(),
              " entries for ", m.size(), " matches");
  OANET_CHECK(m.ratio.empty() || m.ratio.size() == m.size(), where, ", field ratio: ",
              m.ratio.size(), " entries for ", m.size(), " matches");
  OANET_CHECK(m.mutual.empty() || m.mutual.size() == m.size(), where, ", field mutual: ",
              m.mutual.size(), " entries for ", m.size(), " matches");
  check_points(m.keypoints0, "keypoints0", where);
  check_points(m.keypoints1, "keypoints1", where);
  check_indices(m.index0, m.keypoints0.size(), "index0", where);
  check_indices(m.index1, m.keypoints1.size(), "index1", where);
  for (std::size_t i = 0; i < m.ratio.size(); ++i)
    OANET_CHECK(std::isfinite(m.ratio[i]), where, ", field ratio: match ", i, " is not finite");
}

}  // namespace oanet
