// Draws from std::mt19937_64 whose results the C++ standard fixes (unlike the std distributions,
// whose algorithms are implementation-defined): a seed gives the same data order, crops and
// synthetic data with every standard library.
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace oanet {

// The splitmix64 finalizer: decorrelates seeds derived from one another (epochs, positions, files).
inline std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in 0..n−1 (n ≥ 1). The modulo bias is below n / 2⁶⁴: negligible for any data set size.
inline std::int64_t uniform_index(std::mt19937_64& rng, std::int64_t n) {
  return static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(n));
}

// Uniform in [0, 1) from the top 53 bits.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

// Standard normal by Box–Muller (one of the pair; simplicity over speed).
inline double standard_normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]: log is finite
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace oanet
