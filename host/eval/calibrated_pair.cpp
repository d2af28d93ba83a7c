#include "host/eval/calibrated_pair.h"

#include "host/geometry/fundamental.h"

namespace oanet {
namespace {

// Hartley frame → pixels → normalised by the intrinsics.
std::array<double, 2> calibrated(const Matrix3x3& K, const Matrix3x3& T, double x, double y) {
  const auto pixel = unmap_point(T, x, y);
  return unmap_point(K, pixel[0], pixel[1]);
}

}  // namespace

std::vector<double> calibrated_points(const Sample& pair) {
  std::vector<double> xs(pair.xs.begin(), pair.xs.end());  // float64 as in the protocol
  if (!pair.frames) return xs;
  const PairFrames& f = *pair.frames;
  for (std::size_t i = 0; i < xs.size(); i += 4) {
    const auto a = calibrated(f.K1, f.T1, xs[i], xs[i + 1]);
    const auto b = calibrated(f.K2, f.T2, xs[i + 2], xs[i + 3]);
    xs[i] = a[0];
    xs[i + 1] = a[1];
    xs[i + 2] = b[0];
    xs[i + 3] = b[1];
  }
  return xs;
}

std::array<double, 9> calibrated_essential(const Sample& pair, const std::array<double, 9>& e) {
  return pair.frames ? essential_from_network_fundamental(e, *pair.frames) : e;
}

}  // namespace oanet
