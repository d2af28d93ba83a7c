#include "host/data/pose_labels.h"

#include <vector>

#include "host/geometry/episym.h"
#include "host/geometry/geometry_loss.h"

namespace oanet {

std::array<double, 9> unit_essential(const std::array<double, 9>& R,
                                     const std::array<double, 3>& t) {
  std::array<double, 9> e{};
  essential_from_pose<double>(R.data(), t.data(), e.data());
  return e;
}

void episym_labels(const float* xs, std::int64_t n, const std::array<double, 9>& E, float* ys) {
  const std::vector<double> x(xs, xs + 4 * n);         // n×4: the published labels are float64
  std::vector<double> d(static_cast<std::size_t>(n));  // n
  episym<double>(x.data(), E.data(), n, d.data(), 0.0);
  for (std::int64_t i = 0; i < n; ++i) ys[i] = static_cast<float>(d[i]);
}

}  // namespace oanet
