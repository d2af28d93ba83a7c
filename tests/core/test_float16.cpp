// host/core/float16.h: every float16 converts to float and back to its own bits; floats round to
// the nearest float16 with ties to even (held against the two neighbours found by search), and
// overflow, subnormals, infinities and NaN map as IEEE 754 says.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "host/core/float16.h"

namespace oanet {
namespace {

TEST(Float16, EveryValueRoundTrips) {
  for (std::uint32_t bits = 0; bits < 0x10000u; ++bits) {
    const auto h = static_cast<std::uint16_t>(bits);
    const float f = float16_to_float(h);
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(float16_to_float(float_to_float16(f)))) << std::hex << bits;
      continue;
    }
    EXPECT_EQ(float_to_float16(f), h) << std::hex << bits << " = " << f;
  }
}

TEST(Float16, KnownValues) {
  EXPECT_EQ(float16_to_float(0x3c00u), 1.0f);
  EXPECT_EQ(float16_to_float(0x7bffu), 65504.0f);
  EXPECT_EQ(float16_to_float(0x0001u), 0x1p-24f);
  EXPECT_EQ(float16_to_float(0xc000u), -2.0f);
  EXPECT_EQ(float_to_float16(65519.0f), 0x7bffu);  // below the midpoint to 65536
  EXPECT_EQ(float_to_float16(65520.0f), 0x7c00u);  // the midpoint rounds to even: infinity
  EXPECT_EQ(float_to_float16(-1e9f), 0xfc00u);
  EXPECT_EQ(float_to_float16(0x1p-25f), 0x0000u);         // half the smallest subnormal: to even, 0
  EXPECT_EQ(float_to_float16(3 * 0x1p-25f), 0x0002u);     // 1.5 units: to even, 2
  EXPECT_EQ(float_to_float16(1.0f + 0x1p-11f), 0x3c00u);  // tie between 1 and 1 + 2^-10
  EXPECT_EQ(float_to_float16(1.0f + 3 * 0x1p-11f), 0x3c02u);  // tie: to the even mantissa
  EXPECT_EQ(float_to_float16(-0.0f), 0x8000u);
  EXPECT_EQ(float_to_float16(INFINITY), 0x7c00u);
  EXPECT_TRUE(std::isnan(float16_to_float(float_to_float16(NAN))));
}

// Random floats over float16's range: the result is a nearest float16 (no other is closer), and
// on a tie the even one.
TEST(Float16, RoundsToNearestEven) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> exponent(-26.0f, 16.0f);
  for (int i = 0; i < 200000; ++i) {
    const float v = std::exp2(exponent(rng)) * (rng() % 2 ? 1.0f : -1.0f);
    if (std::fabs(v) > 65504.0f) continue;
    const std::uint16_t h = float_to_float16(v);
    const double error = std::fabs(double(float16_to_float(h)) - v);
    for (const int step : {-1, 1}) {
      const auto neighbour = static_cast<std::uint16_t>(h + step);
      if ((neighbour & 0x7fffu) >= 0x7c00u || ((neighbour ^ h) & 0x8000u)) continue;
      const double other = std::fabs(double(float16_to_float(neighbour)) - v);
      EXPECT_LE(error, other) << v;
      if (error == other) {
        EXPECT_EQ(h & 1u, 0u) << "tie at " << v;
      }
    }
  }
}

}  // namespace
}  // namespace oanet
