// Whether a ground-truth R is a rotation. Dumps and pairs files store R as nine numbers; a zero,
// scaled or reflected matrix still gives an "essential matrix" and labels, all wrong.
#pragma once
#include <array>
#include <string>

namespace oanet {

// The largest |(RᵀR − I)ᵢⱼ| accepted, and the largest |det R − 1|: far above the float32
// rounding of a stored rotation (~1e-7) and the six digits of a pairs file, far below any
// matrix that is not a rotation.
inline constexpr double kRotationTolerance = 1e-3;

// Empty when |R| (row-major) is a rotation within kRotationTolerance; otherwise why it is not
// ("not a rotation: ...").
std::string why_not_a_rotation(const std::array<double, 9>& R);

}  // namespace oanet
