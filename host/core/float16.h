// IEEE 754 binary16 on the host: the storage of --precision half's device maps. Conversions are
// exact where they can be (float16 → float always is) and round to nearest, ties to even, where
// they cannot; out-of-range values become ±infinity and NaN stays NaN.
#pragma once
#include <cstdint>

namespace oanet {

float float16_to_float(std::uint16_t bits);
std::uint16_t float_to_float16(float value);
// |value| rounded to the nearest float16, as a float.
inline float round_to_float16(float value) { return float16_to_float(float_to_float16(value)); }

}  // namespace oanet
