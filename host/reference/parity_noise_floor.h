// How far from a fixture's float64 answers one float32 rounding of the model already lands: the
// CPU reference run in double with every parameter moved by one ulp (up or down at random), the
// error of each parity group over a few such draws. Parameters are float32, so these are models an
// exact-arithmetic implementation could equally have been given; what the draws spread over is
// the error a float32 implementation cannot be expected to beat, whatever its arithmetic.
//
// On the default fixture the second stage is that sensitive: its input holds the unnormalized
// episym residual of the first stage's E, and a point near the epipole amplifies E's error ~10²×.
// There one-ulp draws put eval/e_hat at 1.5e-5 … 3.5e-5 against a 3× rule of 2.4e-5, so that
// group passes or fails the rule by the luck of the rounding (docs/numerics.md).
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "host/reference/parity.h"

namespace oanet::reference {

struct ParityNoiseFloor {
  int draws = 0;
  std::map<std::string, double> largest;  // group → the largest error over the draws
};

// |draws| ≥ 1 runs of the double reference, draw d seeded with |seed| + d. Costs |draws| double
// runs of the fixture (≈ 2.5 s each for the default fixture on 2 cores).
ParityNoiseFloor parity_noise_floor(const ParityFixture& fixture, int draws,
                                    std::uint32_t seed = 1);

}  // namespace oanet::reference
