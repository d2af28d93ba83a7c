// A seeded random batch for the whole-model tests: uniform correspondences, half of them labelled
// inliers, a ground-truth pose and virtual points.
#pragma once
#include <cmath>

#include "host/core/model_api.h"
#include "tests/support/compare.h"

namespace oanet::test {

inline Batch random_batch(std::int64_t batch, std::int64_t points, std::int64_t side_channels,
                          std::uint32_t seed) {
  Batch b;
  b.batch = batch;
  b.points = points;
  b.side_channels = side_channels;
  b.xs = random_vector<float>(batch * points * 4, seed);
  b.ys = random_vector<float>(batch * points, seed + 1, 0.0, 2e-4);  // about half < 1e-4
  b.sides = random_vector<float>(batch * points * side_channels, seed + 2, 0.0, 1.0);
  b.virt = random_vector<float>(batch * kVirtualPoints * 4, seed + 3);
  for (std::int64_t s = 0; s < batch; ++s) {
    // A rotation about z by a sample-dependent angle, translation along a fixed unit vector.
    const float a = 0.1f + 0.2f * static_cast<float>(s);
    const float rotation[9] = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
    b.Rs.insert(b.Rs.end(), rotation, rotation + 9);
    b.ts.insert(b.ts.end(), {0.6f, 0.0f, 0.8f});
  }
  return b;
}

}  // namespace oanet::test
