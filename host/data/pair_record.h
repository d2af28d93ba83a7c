// One image pair exactly as the published OANet dump stores it (oanet-implementation.md §5.4):
// the 12 fields of one index across the 12 groups, unfiltered, float32.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace oanet {

// The 12 top-level groups of a dump file, in the published order.
inline constexpr std::array<const char*, 12> kDumpGroups = {
    "xs", "ys", "Rs", "ts", "ratios", "mutuals", "cx1s", "cy1s", "cx2s", "cy2s", "f1s", "f2s"};

struct PairRecord {
  std::int64_t points = 0;     // N
  std::vector<float> xs;       // N×4 (x1, y1, x2, y2), normalized by the intrinsics
  std::vector<float> ys;       // N ground-truth episym distance (numpy version, ε = 0)
  std::array<float, 9> R{};    // relative rotation dR, row-major
  std::array<float, 3> t{};    // unit relative translation dt
  std::vector<float> ratios;   // N nearest / second-nearest descriptor distance
  std::vector<float> mutuals;  // N 1 if the match is a mutual nearest neighbour, else 0
  float cx1 = 0, cy1 = 0, cx2 = 0, cy2 = 0;  // absolute principal points, pixels
  std::array<float, 2> f1{}, f2{};           // [fx, fy] of each image, pixels
};

}  // namespace oanet
