#include "host/data/pixel_scaling.h"

#include <algorithm>

namespace oanet {

double downscale_factor(int width, int height, int max_size) {
  const int longer = std::max(width, height);
  if (max_size <= 0 || longer <= max_size) return 1.0;
  return static_cast<double>(max_size) / static_cast<double>(longer);
}

}  // namespace oanet
