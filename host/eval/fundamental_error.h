// A pair's fundamental matrices against the ground truth, in the images' pixels: the symmetric
// epipolar distance of the pair's ground-truth inliers (ys < geod_th, the set precision/recall
// use) under a method's F. Per point, with the pixel homogeneous points x1, x2,
//   d = √( (x2ᵀFx1)² · (1/((Fx1)₁² + (Fx1)₂²) + 1/((Fᵀx2)₁² + (Fᵀx2)₂²)) )   pixels,
// the root of the summed squares of the two point-to-epipolar-line distances (episym with ε = 0,
// host/geometry/episym.h, then the square root); per pair the median over its inliers. A point
// exactly at an epipole has no epipolar line: its distance is infinite.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "host/core/pair_frames.h"
#include "host/data/dataset.h"

namespace oanet {

// cv::findFundamentalMat(FM_RANSAC) as the F rows run it. The threshold is OpenCV's: the larger
// of the two point-to-line distances, in pixels. OpenCV itself falls back to LMedS below 15
// points; fewer than kMinFundamentalPoints gives no F here (7 would give up to three).
inline constexpr double kFundamentalRansacThreshold = 1.0;  // pixels
inline constexpr double kFundamentalRansacConfidence = 0.9999;
inline constexpr std::int64_t kMinFundamentalPoints = 8;

// One method's F on one pair.
struct EpipolarError {
  bool has_f = false;    // false: the method gave no F (too few matches, RANSAC failed, zero F)
  double median_px = 0;  // with has_f and at least one inlier: the inliers' median distance
};

struct PairFundamental {
  std::int64_t inliers = 0;    // the pair's ground-truth inliers: what each median is over
  EpipolarError ground_truth;  // F_gt = K2⁻ᵀ [t]ₓ R K1⁻¹: the floor the labels' noise leaves
  EpipolarError network;       // with a network: its own F (fundamental mode: T2ᵀ F_n T1;
                               // essential mode: K2⁻ᵀ E K1⁻¹)
  EpipolarError network_ransac;  // with a network: F-RANSAC on logit ≥ T
  EpipolarError ratio_ransac;    // F-RANSAC on the matches with ratio < the ratio test
  EpipolarError ransac;          // F-RANSAC on every match (each keypoint's 1-NN)
};

// |pair|'s correspondences in pixels, N×4 (x1, y1, x2, y2): through T⁻¹ in fundamental mode,
// through K otherwise. Throws oanet::Error naming the pair when it has no intrinsics.
std::vector<double> pixel_points(const Sample& pair);

// d of each row of |pixels| (N×4) under |F| (row-major, any scale).
std::vector<double> symmetric_epipolar_distances(const Matrix3x3& F,
                                                 const std::vector<double>& pixels);

// F-RANSAC on the rows |mask| selects (N; empty: all), with the settings above. OpenCV's RANSAC
// seeds its own generator on each call (cv::theRNG() plays no part), so the same matches give
// the same F. Empty when fewer than kMinFundamentalPoints are selected or OpenCV finds none.
std::optional<Matrix3x3> ransac_fundamental(const std::vector<double>& pixels,
                                            const std::vector<bool>& mask);

// The ground truth's F and the network's output |e| (last stage) as a pixel F, unit norm.
// Throw oanet::Error naming the pair when it has no intrinsics.
Matrix3x3 ground_truth_fundamental(const Sample& pair);
Matrix3x3 network_fundamental(const Sample& pair, const std::array<double, 9>& e);

// The measurement of |F| (empty, zero or not finite: no F) on |pair|'s ground-truth inliers.
EpipolarError epipolar_error(const std::optional<Matrix3x3>& F, const std::vector<double>& pixels,
                             const Sample& pair, double geod_th);

// Every row of PairFundamental for |pair|; the network rows with |logits| and |e| (both or
// neither), RANSAC on logit ≥ |logit_threshold|. The pair needs intrinsics and ratios.
PairFundamental evaluate_fundamental(const Sample& pair, const std::vector<double>* logits,
                                     const std::array<double, 9>* e, double geod_th,
                                     double logit_threshold, double ratio_threshold);

}  // namespace oanet
