#include "layers/rank_sync_ops.h"

#include <algorithm>
#include <span>

#include "base/error.h"
#include "host/parallel/global_moments.h"
#include "layers/float_pair.h"

namespace oanet::layers {
namespace {

constexpr std::uint64_t kFloat = sizeof(float);

// Consecutive staging ranges of the sizes of |ranges|.
std::vector<rt::BufferRange> staging_ranges(const Recorder& rec,
                                            const std::vector<rt::BufferRange>& ranges) {
  const rt::Buffer& staging = *rec.rank_sync().staging;
  std::vector<rt::BufferRange> out;
  std::uint64_t offset = 0;
  for (const rt::BufferRange& r : ranges) {
    out.push_back({&staging, offset, r.size});
    offset += r.size;
  }
  OANET_CHECK(offset <= staging.size_bytes(), "rank staging buffer of ", staging.size_bytes(),
              " bytes is smaller than the ", offset, " bytes exchanged");
  return out;
}

// |ranges| → staging, the host step |exchange| on the staged floats, staging → |ranges|.
template <class Exchange>
void record_exchange(const Recorder& rec, const std::vector<rt::BufferRange>& ranges,
                     Exchange exchange, const std::string& label) {
  const std::vector<rt::BufferRange> staged = staging_ranges(rec, ranges);
  std::vector<rt::Binding> access;
  std::uint64_t bytes = 0;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    rec.graph().copy(ranges[i], staged[i], label + "_to_host");
    access.push_back(rt::read_writes(staged[i]));
    bytes += ranges[i].size;
  }
  const rt::Buffer* staging = rec.rank_sync().staging;
  rec.host_step(
      [staging, bytes, exchange] {
        exchange(std::span<float>(static_cast<float*>(staging->mapped()), bytes / kFloat));
      },
      std::move(access), label);
  for (std::size_t i = 0; i < ranges.size(); ++i)
    rec.graph().copy(staged[i], ranges[i], label + "_to_device");
}

}  // namespace

std::uint64_t rank_staging_floats(std::uint64_t parameter_floats, std::uint32_t max_channels) {
  return std::max<std::uint64_t>(parameter_floats, 4 * std::uint64_t(max_channels));
}

void record_mean_over_ranks(const Recorder& rec, const std::vector<rt::BufferRange>& ranges,
                            const std::string& what) {
  parallel::Communicator* ranks = rec.rank_sync().ranks;
  record_exchange(
      rec, ranges,
      [ranks, what](std::span<float> values) { parallel::mean_over_ranks(*ranks, values, what); },
      "rank_mean");
}

void record_global_moments(const Recorder& rec, rt::BufferRange mean, rt::BufferRange var,
                           std::uint32_t channels, const std::string& what) {
  const std::uint64_t g_count = channels;
  OANET_CHECK(mean.size == 2 * g_count * kFloat && var.size == mean.size,
              "record_global_moments: statistics of ", mean.size, " and ", var.size,
              " bytes for ", channels, " channels");
  parallel::Communicator* ranks = rec.rank_sync().ranks;
  record_exchange(
      rec, {mean, var},
      [ranks, g_count, what](std::span<float> v) {  // mean hi, mean lo, var hi, var lo
        std::vector<double> mu(g_count), var_values(g_count);
        for (std::uint64_t g = 0; g < g_count; ++g) {
          mu[g] = double(v[g]) + double(v[g_count + g]);
          var_values[g] = double(v[2 * g_count + g]) + double(v[3 * g_count + g]);
        }
        parallel::make_moments_global(*ranks, mu, var_values, what);
        for (std::uint64_t g = 0; g < g_count; ++g) {
          const FloatPair m = float_pair(mu[g]), s = float_pair(var_values[g]);
          v[g] = m.hi;
          v[g_count + g] = m.lo;
          v[2 * g_count + g] = s.hi;
          v[3 * g_count + g] = s.lo;
        }
      },
      "rank_batch_norm_stats");
}

}  // namespace oanet::layers
