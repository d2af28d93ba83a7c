// Seeded synthetic two-view problems for the geometry tests: points seen by two calibrated
// cameras (normalized coordinates), with optional noise, so XwX has one small eigenvalue and a
// healthy gap, as in training.
#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

namespace oanet::test {

struct SyntheticPair {
  std::vector<double> xs;  // n×4 (x1, y1, x2, y2)
  std::vector<double> R;   // 9, row-major
  std::vector<double> t;   // 3, unit
};

inline SyntheticPair synthetic_pair(std::int64_t n, std::uint32_t seed, double noise) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), depth(2.0, 6.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.3 * unit(rng), axis).toRotationMatrix();
  const Eigen::Vector3d translation = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
  SyntheticPair pair;
  for (int k = 0; k < 3; ++k) {
    for (int l = 0; l < 3; ++l) pair.R.push_back(rotation(k, l));
    pair.t.push_back(translation(k));
  }
  for (std::int64_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x1(unit(rng), unit(rng), 1.0);
    const Eigen::Vector3d world = depth(rng) * x1;
    const Eigen::Vector3d in_second = rotation * world + translation;
    pair.xs.push_back(x1(0) + noise * gauss(rng));
    pair.xs.push_back(x1(1) + noise * gauss(rng));
    pair.xs.push_back(in_second(0) / in_second(2) + noise * gauss(rng));
    pair.xs.push_back(in_second(1) / in_second(2) + noise * gauss(rng));
  }
  return pair;
}

}  // namespace oanet::test
