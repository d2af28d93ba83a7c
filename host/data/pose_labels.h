// Ground truth from a relative pose, as the published dump computes it: E = [t]× R and the label
// of each correspondence, the numpy episym (ε = 0, double precision, dump_match/geom.py).
#pragma once
#include <array>
#include <cstdint>

namespace oanet {

// E = [t]× R, row-major, divided by its Frobenius norm. |R| row-major 3×3, |t| 3 (any length > 0).
// (host/geometry's essential_from_pose is the same formula for the training path; this one is in
// double for labels and virtual points and has no dependency on the reference implementation.)
std::array<double, 9> unit_essential(const std::array<double, 9>& R,
                                     const std::array<double, 3>& t);

// ys_i = (x2ᵀ E x1)² [1/((E x1)₀² + (E x1)₁²) + 1/((Eᵀ x2)₀² + (Eᵀ x2)₁²)] with no epsilon.
// |xs|: n×4 (x1, y1, x2, y2); writes |ys| (n). Scale-invariant in E.
void episym_labels(const float* xs, std::int64_t n, const std::array<double, 9>& E, float* ys);

}  // namespace oanet
