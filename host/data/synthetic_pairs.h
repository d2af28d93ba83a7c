// Synthetic two-view matching data whose statistics are those of SIFT nearest-neighbour matches
// on real photos (measured on the Strecha training dumps: docs/data.md, "Synthetic against
// real"): a 3-D scene in front of two cameras (host/data/synthetic_scene.h); true matches with
// keypoint noise at the image's pixel scale; wrong matches near their epipolar lines, which the
// labels call inliers (a third of the real labelled inliers); and wrong matches of the kinds
// real matching produces off the lines — uniform mismatches, locally consistent wrong matches (a
// patch matched to the wrong place) and repeated structure (a point matched to its repetition).
// Ratio and mutual follow the laws measured for each. Labels are the numpy episym under the true
// pose, as in the published dump.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/data/pair_record.h"

namespace oanet {

struct SynthOptions {
  std::int64_t pairs = 100;
  std::int64_t points = 2000;      // correspondences per pair (maximum)
  std::int64_t min_points = 2000;  // each pair draws N uniformly in [min_points, points]
  // Each pair draws its outlier fraction (the share the labels call outliers, ys >= the
  // default obj_geod_th) uniformly in [outlier_min, outlier_max]; real pairs: 55-88 %.
  double outlier_min = 0.50;
  double outlier_max = 0.95;
  // Each pair draws σ uniformly in [noise_min, noise_max]: the per-coordinate Gaussian noise, in
  // pixels, of the finest keypoints of its true matches in both images. Each SIFT octave, at half
  // the resolution of the one below, holds a quarter of its keypoints and localizes them half as
  // well: 3/4 of the keypoints have σ, 3/16 2σ, 3/64 4σ and the rest 8σ, so that the median
  // Sampson distance of a true match from its epipolar line is kMedianSampsonPerSigma σ.
  double noise_min = 0.10;
  double noise_max = 0.40;
  // Each pair draws the share of its labelled inliers that are wrong matches near their epipolar
  // lines uniformly in [near_line_min, near_line_max]; real pairs: ~40 %. 0 gives clean labels
  // (every labelled inlier a true match), the easy set a short run learns from.
  double near_line_min = 0.20;
  double near_line_max = 0.60;
  std::uint64_t seed = 0;
  // Throws oanet::Error naming the option that is out of range.
  void validate() const;
};

// The easy, learnable set of `oanet demo` and of the short training tests (the defaults above,
// the statistics of real matches, are what pretraining needs): outlier fractions of 10-95 % and
// clean labels, every labelled inlier a true match. The demo's model (C 32, K 16, B 8, lr 3e-3,
// 400 pairs of 96-128 points) reaches 21-26 % network mAP@20 over steps 60-120 on it, against
// 4 % at steps 20 and 40 on the defaults (CPU reference, 2026-12-25).
SynthOptions easy_synth_options();

// Pair |index| of the data set of |options|: a pure function of (options, index), so a pair does
// not depend on how many pairs are generated.
PairRecord synthesize_pair(const SynthOptions& options, std::int64_t index);

// Solves Σ_o P(o) erf(m / (2^o √2)) = ½ for the octave shares above.
inline constexpr double kMedianSampsonPerSigma = 0.8016;

// What each correspondence of a synthetic pair is (what a test knows and a dump does not).
enum class MatchKind : std::uint8_t { kTrue, kNearLine, kWrong };
struct SyntheticPair {
  PairRecord record;
  std::vector<MatchKind> kinds;  // one per correspondence, in the record's order
};
SyntheticPair synthesize_pair_with_kinds(const SynthOptions& options, std::int64_t index);

// Writes options.pairs pairs to |path| in the dump layout, replacing |path| only once every pair
// is written. Before the first pair, the file's size (dump_file_bytes at --points) is checked
// against the machine's memory (the writer holds it twice) and the free space of |path|'s folder;
// an oanet::Error names the options and the limit. |progress| (may be empty) is called with (pairs
// done, total) after each pair.
void write_synthetic_dataset(const SynthOptions& options, const std::string& path,
                             const std::function<void(std::int64_t, std::int64_t)>& progress);

}  // namespace oanet
