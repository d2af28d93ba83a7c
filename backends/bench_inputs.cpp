#include "backends/bench_inputs.h"

#include <random>

namespace oanet::backends {

Batch bench_batch(std::int64_t b, std::int64_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1), label(0, 2e-4f);
  Batch batch;
  batch.batch = b;
  batch.points = n;
  batch.xs.resize(b * n * 4);
  for (float& x : batch.xs) x = u(rng);
  batch.ys.resize(b * n);
  for (float& y : batch.ys) y = label(rng);
  batch.virt.resize(b * kVirtualPoints * 4);
  for (float& v : batch.virt) v = u(rng);
  for (std::int64_t s = 0; s < b; ++s) {
    batch.Rs.insert(batch.Rs.end(), {1, 0, 0, 0, 1, 0, 0, 0, 1});
    batch.ts.insert(batch.ts.end(), {0.6f, 0.0f, 0.8f});
  }
  return batch;
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace oanet::backends
