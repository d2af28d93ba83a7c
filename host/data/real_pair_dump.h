// `oanet dump`: real images and a pairs file with ground truth → the published dump layout.
// Coordinates are normalized by each image's absolute K (x = K⁻¹ [u v 1]ᵀ; these pairs files have
// no centre-offset convention), labels are the numpy episym under T_0to1, Rs/ts = R and unit t.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/data/pair_record.h"
#include "host/data/pairs_file.h"
#include "host/data/sift_matching.h"

namespace oanet {

// The published dump drops pairs whose translation is this short (no epipolar geometry).
inline constexpr double kMinBaseline = 1e-5;

// One pair from its features: image 0 is the published "image 1" (x1), image 1 is x2.
// Throws oanet::Error naming the line if the pair has a zero baseline.
PairRecord make_real_pair(const PairEntry& entry, const ImageFeatures& image0,
                          const ImageFeatures& image1, const std::string& pairs_path);

// K⁻¹ [u v 1]ᵀ for an upper-triangular K (row-major).
void normalize_point(const std::array<double, 9>& K, double u, double v, double& x, double& y);

struct DumpSummary {
  std::int64_t written = 0;
  std::vector<std::string> skipped;  // one reason per pair left out (zero baseline)
};

// Moves the keypoints of image |name| (of |size|) before any pair uses them, in place: e.g. to
// where a distortion-free camera with the pairs file's K would have seen them. May throw
// oanet::Error.
using KeypointTransform =
    std::function<void(const std::string& name, cv::Size size, std::vector<cv::Point2f>& points)>;

// Extracts SIFT once per image (cached across pairs), matches, labels and writes every pair of
// |pairs| to |output|, replaced only once every pair is written (a failure leaves it as it was).
// Images are |images_dir|/name. |progress| (may be empty) gets (done, total). |transform| (may
// be empty) is applied to each image's keypoints once, after SIFT.
DumpSummary write_real_dataset(const std::vector<PairEntry>& pairs, const std::string& pairs_path,
                               const std::string& images_dir, const std::string& output,
                               const SiftOptions& sift,
                               const std::function<void(std::int64_t, std::int64_t)>& progress,
                               const KeypointTransform& transform = {});

}  // namespace oanet
