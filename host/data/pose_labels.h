// Ground truth from a relative pose, as the published dump computes it: the unit E = [t]× R and
// the label of each correspondence, the numpy episym (ε = 0, double precision, dump_match/geom.py).
// Thin array wrappers over host/geometry (essential_from_pose, episym), in double.
#pragma once
#include <array>
#include <cstdint>

namespace oanet {

// E = [t]× R, row-major, unit Frobenius norm. |R| row-major 3×3, |t| 3 (any length > 0).
// Throws oanet::Error for a zero or non-finite translation.
std::array<double, 9> unit_essential(const std::array<double, 9>& R,
                                     const std::array<double, 3>& t);

// ys_i = (x2ᵀ E x1)² [1/((E x1)₀² + (E x1)₁²) + 1/((Eᵀ x2)₀² + (Eᵀ x2)₁²)], no epsilon, in double.
// |xs|: n×4 (x1, y1, x2, y2); writes |ys| (n). Scale-invariant in E.
void episym_labels(const float* xs, std::int64_t n, const std::array<double, 9>& E, float* ys);

}  // namespace oanet
