// Symmetric epipolar distance (squared, normalized coordinates):
//   d = (x2ᵀ E x1)² · [1/((E x1)₀² + (E x1)₁² + ε) + 1/((Eᵀ x2)₀² + (Eᵀ x2)₁² + ε)]
// with E row-major from the 9-vector e and ε = 1e-15 (the published torch version).
#pragma once
#include <cstdint>

namespace oanet {

inline constexpr double kEpisymEpsilon = 1e-15;

// |xs|: n×4 (x1, y1, x2, y2) row-major; |e|: 9; writes |d| (n).
template <class T>
void episym(const T* xs, const T* e, std::int64_t n, T* d, double eps = kEpisymEpsilon);

// Accumulates dL/de += Σ_i d_d[i] · ∂d_i/∂e into |d_e| (9).
template <class T>
void episym_backward_e(const T* xs, const T* e, const T* d_d, std::int64_t n, T* d_e,
                       double eps = kEpisymEpsilon);

}  // namespace oanet
