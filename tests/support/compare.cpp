#include "tests/support/compare.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace oanet::test {

double relative_error(const double* a, const double* b, std::size_t n, double scale_floor) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double d = std::abs(a[i] - b[i]);
    if (std::isnan(d)) return INFINITY;
    diff = std::max(diff, d);
    scale = std::max(scale, std::abs(b[i]));
  }
  scale = std::max(scale, scale_floor);
  if (scale == 0.0) return diff;
  return diff / scale;
}

std::string fixture_path(const std::string& name) {
  return std::string(OANET_TEST_FIXTURES_DIR) + "/" + name;
}

std::string shared_path(const std::string& relative) {
  std::filesystem::path p = std::filesystem::path(OANET_SHARED_DIR) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

}  // namespace oanet::test
