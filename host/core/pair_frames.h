// The image frames of one pair in fundamental mode (oanet-implementation.md §5.3): the intrinsics
// K built from the dump's f and c, and the Hartley normalisation T of each image's pixel points.
// The network sees x̂ = T·x_pixel and returns F_n with x̂2ᵀ F_n x̂1 = 0; these take it back to the
// calibrated E = K2ᵀ T2ᵀ F_n T1 K1 (host/geometry/fundamental.h).
#pragma once
#include <array>

namespace oanet {

using Matrix3x3 = std::array<double, 9>;  // row-major 3×3

// The pixel intrinsics alone: what measuring in pixels needs, in either mode.
struct PairIntrinsics {
  Matrix3x3 K1{}, K2{};
};

struct PairFrames {
  Matrix3x3 K1{}, K2{};  // pixel intrinsics [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] of each image
  Matrix3x3 T1{}, T2{};  // Hartley normalisation of each image's pixel points
};

}  // namespace oanet
