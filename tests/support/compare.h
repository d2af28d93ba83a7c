// Test helpers: relative errors as the parity fixtures define them, seeded random data, paths.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace oanet::test {

// max|a − b| / max|b| (0 when both are all zero). |scale_floor| > 0 replaces a smaller max|b|.
double relative_error(const double* a, const double* b, std::size_t n, double scale_floor = 0.0);

template <class A, class B>
double relative_error(const std::vector<A>& a, const std::vector<B>& b, double scale_floor = 0.0) {
  std::vector<double> da(a.begin(), a.end()), db(b.begin(), b.end());
  if (da.size() != db.size()) return 1e300;
  return relative_error(da.data(), db.data(), da.size(), scale_floor);
}

// Uniform values in [lo, hi) from a fixed seed.
template <class T>
std::vector<T> random_vector(std::size_t n, std::uint32_t seed, double lo = -1.0, double hi = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(lo, hi);
  std::vector<T> v(n);
  for (auto& x : v) x = static_cast<T>(dist(rng));
  return v;
}

// tests/fixtures/<name>, shipped with the repository.
std::string fixture_path(const std::string& name);
// ../shared/<relative> when the shared folder is present (optional checks), else "".
std::string shared_path(const std::string& relative);

}  // namespace oanet::test
