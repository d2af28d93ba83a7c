#include "host/data/rotation_check.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"

namespace oanet {

std::string why_not_a_rotation(const std::array<double, 9>& R) {
  double deviation = 0;  // max |RᵀR − I|
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += R[k * 3 + i] * R[k * 3 + j];
      deviation = std::max(deviation, std::abs(dot - (i == j ? 1.0 : 0.0)));
    }
  }
  if (!(deviation <= kRotationTolerance))
    return detail::concat("not a rotation: max |R^T R - I| is ", deviation, " (tolerance ",
                          kRotationTolerance, ")");
  const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
  if (!(std::abs(det - 1) <= kRotationTolerance))
    return detail::concat("not a rotation: its determinant is ", det,
                          ", expected +1 (a reflection)");
  return {};
}

}  // namespace oanet
