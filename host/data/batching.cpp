#include "host/data/batching.h"

#include <algorithm>
#include <numeric>
#include <random>

#include "base/error.h"
#include "host/data/seeded_random.h"

namespace oanet {
namespace {

// The first |k| entries of a uniformly random permutation of 0..n−1 (partial Fisher–Yates).
std::vector<std::int64_t> choose_without_replacement(std::int64_t n, std::int64_t k,
                                                     std::mt19937_64& rng) {
  std::vector<std::int64_t> idx(static_cast<std::size_t>(n));
  std::iota(idx.begin(), idx.end(), 0);
  for (std::int64_t i = 0; i < k; ++i) std::swap(idx[i], idx[i + uniform_index(rng, n - i)]);
  idx.resize(static_cast<std::size_t>(k));
  return idx;
}

void append_sample(const Sample& s, const std::vector<std::int64_t>& rows, Batch& b) {
  for (std::int64_t i : rows) {
    b.xs.insert(b.xs.end(), s.xs.begin() + 4 * i, s.xs.begin() + 4 * i + 4);
    b.ys.push_back(s.ys[i]);
    b.sides.insert(b.sides.end(), s.sides.begin() + s.side_channels * i,
                   s.sides.begin() + s.side_channels * (i + 1));
  }
  b.Rs.insert(b.Rs.end(), s.R.begin(), s.R.end());
  b.ts.insert(b.ts.end(), s.t.begin(), s.t.end());
  b.virt.insert(b.virt.end(), s.virt.begin(), s.virt.end());
  if (s.frames) b.frames.push_back(*s.frames);
}

}  // namespace

Batch make_batch(const std::vector<Sample>& samples, std::uint64_t crop_seed) {
  OANET_CHECK(!samples.empty(), "make_batch: a batch needs at least one sample");
  Batch b;
  b.batch = static_cast<std::int64_t>(samples.size());
  b.side_channels = samples.front().side_channels;
  b.points = samples.front().points;
  for (const Sample& s : samples) {
    OANET_CHECK(s.side_channels == b.side_channels, "make_batch: pair ", s.index, " has ",
                s.side_channels, " side channels, pair ", samples.front().index, " has ",
                b.side_channels);
    OANET_CHECK(s.virt.size() == static_cast<std::size_t>(kVirtualPoints) * 4, "make_batch: pair ",
                s.index, " has no virtual points");
    OANET_CHECK(s.frames.has_value() == samples.front().frames.has_value(), "make_batch: pair ",
                s.index, " and pair ", samples.front().index,
                " disagree on the fundamental mode (one has Hartley frames, the other not)");
    b.points = std::min(b.points, s.points);
  }
  std::mt19937_64 rng(crop_seed);
  for (const Sample& s : samples) {
    std::vector<std::int64_t> rows(static_cast<std::size_t>(s.points));
    if (s.points > b.points) {
      rows = choose_without_replacement(s.points, b.points, rng);
    } else {
      std::iota(rows.begin(), rows.end(), 0);
    }
    append_sample(s, rows, b);
  }
  return b;
}

}  // namespace oanet
