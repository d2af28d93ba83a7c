#include "host/reference/parity_noise_floor.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "base/error.h"
#include "host/reference/reference_parity.h"

namespace oanet::reference {
namespace {

// Every parameter one ulp up or down, by a fair coin per value.
ModelState<float> one_ulp_away(const ModelState<float>& state, std::uint32_t seed) {
  ModelState<float> moved = state;
  std::mt19937 rng(seed);
  std::bernoulli_distribution up(0.5);
  for (float& v : moved.parameters) v = std::nextafter(v, up(rng) ? INFINITY : -INFINITY);
  return moved;
}

}  // namespace

ParityNoiseFloor parity_noise_floor(const ParityFixture& fixture, int draws, std::uint32_t seed) {
  OANET_CHECK(draws >= 1, "parity noise floor: needs at least one draw, got ", draws);
  ParityNoiseFloor floor;
  floor.draws = draws;
  for (int d = 0; d < draws; ++d) {
    ParityFixture moved = fixture;
    moved.state = one_ulp_away(fixture.state, seed + static_cast<std::uint32_t>(d));
    const ParityRun run = run_reference_parity<double>(moved);
    for (const ParityGroup& g : compare_parity(fixture, run, ParityPrecision::kDouble)) {
      auto [largest, fresh] = floor.largest.emplace(g.name, g.error);
      if (!fresh) largest->second = std::max(largest->second, g.error);
    }
  }
  return floor;
}

}  // namespace oanet::reference
