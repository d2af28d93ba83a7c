// A small valid pair for the data tests.
#pragma once
#include <cstdint>

#include "host/data/pair_record.h"
#include "host/data/synthetic_pairs.h"

namespace oanet::test {

// A synthetic pair with |points| correspondences, half of them outliers (deterministic).
inline PairRecord small_pair(std::int64_t points = 64, std::int64_t index = 0) {
  SynthOptions o;
  o.pairs = 1;
  o.points = o.min_points = points;
  o.outlier_min = o.outlier_max = 0.5;
  o.seed = 7;
  return synthesize_pair(o, index);
}

}  // namespace oanet::test
