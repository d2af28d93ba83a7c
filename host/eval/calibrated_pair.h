// The protocol measures poses on coordinates normalised by the intrinsics (§4.1). In fundamental
// mode a sample's points and the network's F are in the Hartley frames of its pixels: the
// published test takes them back first (E = K2ᵀ T2ᵀ F T1 K1, points through T⁻¹, then K⁻¹).
// In essential mode both are returned as they are.
#pragma once
#include <array>
#include <vector>

#include "host/data/dataset.h"

namespace oanet {

// N×4 (x1, y1, x2, y2), float64, normalised by the intrinsics.
std::vector<double> calibrated_points(const Sample& pair);

// The network's last-stage |e| of |pair| as an essential matrix (row-major, any scale).
std::array<double, 9> calibrated_essential(const Sample& pair, const std::array<double, 9>& e);

}  // namespace oanet
