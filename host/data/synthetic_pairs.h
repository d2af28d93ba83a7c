// Synthetic two-view matching data that resembles SIFT nearest-neighbour matches on real photos:
// a 3-D scene (planes and clutter) in front of two cameras with realistic intrinsics and baseline,
// true matches with pixel noise, and outliers of the kinds real matching produces — uniform
// mismatches, locally consistent wrong matches (a patch matched to the wrong place) and repeated
// structure (a point matched to its repetition) — with ratio and mutual values that correlate
// with correctness. Labels are the numpy episym under the true pose, as in the published dump.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "host/data/pair_record.h"

namespace oanet {

struct SynthOptions {
  std::int64_t pairs = 100;
  std::int64_t points = 2000;      // correspondences per pair (maximum)
  std::int64_t min_points = 2000;  // each pair draws N uniformly in [min_points, points]
  double outlier_min = 0.10;       // each pair draws its outlier fraction uniformly in
  double outlier_max = 0.95;       //   [outlier_min, outlier_max]
  std::uint64_t seed = 0;
  // Throws oanet::Error naming the option that is out of range.
  void validate() const;
};

// Pair |index| of the data set of |options|: a pure function of (options, index), so a pair does
// not depend on how many pairs are generated.
PairRecord synthesize_pair(const SynthOptions& options, std::int64_t index);

// Writes options.pairs pairs to |path| in the dump layout, replacing |path| only once every pair
// is written. Before the first pair, the file's size (dump_file_bytes at --points) is checked
// against the machine's memory (the writer holds it twice) and the free space of |path|'s folder;
// an oanet::Error names the options and the limit. |progress| (may be empty) is called with (pairs
// done, total) after each pair.
void write_synthetic_dataset(const SynthOptions& options, const std::string& path,
                             const std::function<void(std::int64_t, std::int64_t)>& progress);

}  // namespace oanet
