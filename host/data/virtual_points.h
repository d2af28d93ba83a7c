// Virtual correspondences for the geometry loss (§3.4): the 20×20 grid arange(−1, 1, 0.1)² in
// both images, moved onto the true E by the optimal (Hartley–Sturm) correction, cv::correctMatches,
// so that every virtual pair satisfies x2ᵀ E x1 = 0.
#pragma once
#include <array>
#include <vector>

#include "host/core/model_api.h"

namespace oanet {

// |E| row-major (any non-zero scale). Returns kVirtualPoints×4 (x1, y1, x2, y2), point k at grid
// column k % 20 and row k / 20 (numpy meshgrid + flatten order).
std::vector<float> virtual_correspondences(const std::array<double, 9>& E);

}  // namespace oanet
