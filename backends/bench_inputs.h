// What both sides of `oanet bench model` (CPU reference and Vulkan) time: the same synthetic batch
// and the same median-of-repeats clock, so their figures compare in one run.
#pragma once
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <vector>

#include "host/core/model_api.h"

namespace oanet::backends {

// B×N correspondences uniform in [−1, 1], labels around the inlier threshold (about half
// inliers), identity rotation, a fixed unit translation, virtual points uniform in [−1, 1]. The
// values do not matter for timing; they only have to be finite and reproducible.
Batch bench_batch(std::int64_t batch, std::int64_t points, std::uint32_t seed);

// Process CPU time in seconds (all threads).
double process_cpu_seconds();

struct Median {
  double wall_s = 0, cpu_s = 0;
};

// Medians of wall time and of process CPU time over |repeats| runs after one warm-up run
// (pipelines, recording, first touch). On a loaded machine the CPU time still measures the work
// of one thread; the wall time does not.
template <class F>
Median median_seconds(int repeats, F&& run) {
  run();
  std::vector<double> wall, cpu;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_seconds();
    run();
    cpu.push_back(process_cpu_seconds() - cpu_start);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

}  // namespace oanet::backends
