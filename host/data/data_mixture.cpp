#include "host/data/data_mixture.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "base/error.h"
#include "host/data/seeded_random.h"

namespace oanet {
namespace {

// File 0 keeps the run's seed, so that a one-file run is today's single-file order.
std::uint64_t source_seed(std::uint64_t seed, std::size_t source) {
  return source == 0 ? seed : mix_seed(seed ^ mix_seed(0xda7a0000ULL + source));
}

}  // namespace

DataSource parse_data_source(const std::string& spec) {
  DataSource source{spec, 1.0};
  const std::size_t colon = spec.rfind(':');
  if (colon == std::string::npos || colon + 1 == spec.size()) return source;
  const std::string tail = spec.substr(colon + 1);
  char* end = nullptr;
  errno = 0;
  const double weight = std::strtod(tail.c_str(), &end);
  if (end != tail.c_str() + tail.size()) return source;  // not a number: part of the path
  OANET_CHECK(errno == 0 && std::isfinite(weight) && weight > 0, "--data ", spec,
              ": the weight after ':' must be a positive finite number, got '", tail, "'");
  source.path = spec.substr(0, colon);
  source.weight = weight;
  return source;
}

MixtureSampler::MixtureSampler(const std::vector<std::int64_t>& sizes,
                               const std::vector<double>& weights, std::uint64_t seed)
    : seed_(seed) {
  OANET_CHECK(!sizes.empty() && sizes.size() == weights.size(),
              "internal: the data mixture needs one weight per file");
  double total = 0;
  for (double w : weights) {
    OANET_CHECK(std::isfinite(w) && w > 0, "data weights must be positive, got ", w);
    total += w;
  }
  double running = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    samplers_.emplace_back(sizes[i], source_seed(seed, i));
    running += weights[i];
    cumulative_.push_back(i + 1 == sizes.size() ? 1.0 : running / total);
  }
}

int MixtureSampler::draw_source() {
  std::mt19937_64 rng(mix_seed(mix_seed(seed_ ^ 0x3a77e5ULL) ^ static_cast<std::uint64_t>(draws_)));
  const double u = uniform01(rng);
  int source = 0;
  while (u >= cumulative_[static_cast<std::size_t>(source)]) ++source;
  ++draws_;
  return source;
}

MixtureBatch MixtureSampler::next(std::int64_t batch_size) {
  MixtureBatch batch;
  if (samplers_.size() == 1) {
    const SampledBatch one = samplers_[0].next(batch_size);
    for (std::int64_t index : one.indices) batch.pairs.push_back({0, index});
    batch.crop_seed = one.crop_seed;
    return batch;
  }
  OANET_CHECK(batch_size > 0, "batch size must be positive, got ", batch_size);
  batch.crop_seed = mix_seed(mix_seed(seed_ ^ 0xc209ULL) ^ static_cast<std::uint64_t>(draws_));
  for (std::int64_t slot = 0; slot < batch_size; ++slot) {
    const int source = draw_source();
    const SampledBatch one = samplers_[static_cast<std::size_t>(source)].next(1);
    batch.pairs.push_back({source, one.indices.front()});
  }
  return batch;
}

MixtureState MixtureSampler::state() const {
  MixtureState state;
  for (const EpochSampler& sampler : samplers_)
    state.sources.push_back({sampler.state().epoch, sampler.state().position});
  state.draws = draws_;
  return state;
}

void MixtureSampler::restore(const MixtureState& state) {
  OANET_CHECK(state.sources.size() == samplers_.size(),
              "cannot resume the data order: the run "
              "drew from ",
              state.sources.size(), " data files, this one has ", samplers_.size());
  OANET_CHECK(state.draws >= 0, "cannot resume the data order: ", state.draws, " draws");
  for (std::size_t i = 0; i < samplers_.size(); ++i) {
    SamplerState restored = samplers_[i].state();
    restored.epoch = state.sources[i].epoch;
    restored.position = state.sources[i].position;
    samplers_[i].restore(restored);
  }
  draws_ = state.draws;
}

}  // namespace oanet
