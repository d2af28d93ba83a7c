#include "host/core/float16.h"

#include <bit>
#include <cmath>

namespace oanet {

float float16_to_float(std::uint16_t bits) {
  const float sign = (bits & 0x8000u) ? -1.0f : 1.0f;
  const int exponent = (bits >> 10) & 0x1f;
  const int mantissa = bits & 0x3ff;
  if (exponent == 0x1f) return mantissa ? NAN : sign * INFINITY;
  if (exponent == 0) return sign * std::ldexp(float(mantissa), -24);  // subnormal (or zero)
  return sign * std::ldexp(float(mantissa | 0x400), exponent - 25);
}

std::uint16_t float_to_float16(float value) {
  const std::uint32_t f = std::bit_cast<std::uint32_t>(value);
  const std::uint16_t sign = static_cast<std::uint16_t>((f >> 16) & 0x8000u);
  const std::uint32_t magnitude = f & 0x7fffffffu;
  if (magnitude >= 0x7f800000u)  // infinity or NaN (a quiet NaN keeps a mantissa bit)
    return sign | 0x7c00u | (magnitude > 0x7f800000u ? 0x200u : 0u);
  // Round |value| to a multiple of the float16 ulp at its binade, in float arithmetic (exact:
  // the scaled value has at most 24 significant bits and nearbyint rounds ties to even).
  const float a = std::bit_cast<float>(magnitude);
  const int binade = a < 0x1p-14f ? -14 : std::ilogb(a);           // subnormals share the lowest
  const float units = std::nearbyint(std::ldexp(a, 10 - binade));  // in ulps of 2^(binade − 10)
  const float rounded = std::ldexp(units, binade - 10);
  if (rounded > 65504.0f) return sign | 0x7c00u;  // past the largest float16: overflow
  if (rounded < 0x1p-14f)                         // subnormal: the mantissa counts 2^-24 units
    return sign | static_cast<std::uint16_t>(std::ldexp(rounded, 24));
  const int e = std::ilogb(rounded);
  const auto m = static_cast<std::uint32_t>(std::ldexp(rounded, 10 - e)) - 0x400u;
  return sign | static_cast<std::uint16_t>(((e + 15) << 10) | m);
}

}  // namespace oanet
