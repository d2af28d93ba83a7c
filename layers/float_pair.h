// A double constant as the float pair hi + lo the kernels take (shaders/net/float_pair.glsl), for
// push constants such as the normalizations' ε: 1e-3 and 1e-5 are not floats.
#pragma once

namespace oanet::layers {

struct FloatPair {
  float hi = 0, lo = 0;
};

inline FloatPair float_pair(double v) {
  const float hi = static_cast<float>(v);
  return {hi, static_cast<float>(v - static_cast<double>(hi))};
}

}  // namespace oanet::layers
