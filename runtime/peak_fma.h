// The device-ceiling kernel (shaders/runtime/peak_fma.comp): |groups| workgroups of |local| invocations
// each run 8 independent vec4 FMA chains for |iterations| steps and store one value per
// invocation into |y| (local × groups floats), so nothing is optimised away.
#pragma once
#include <cstdint>

#include "runtime/graph.h"

namespace oanet::rt {

// FLOPs one dispatch performs: 64 per invocation per iteration.
inline double peak_fma_flops(std::uint32_t local, std::uint32_t groups, std::uint32_t iterations) {
  return 64.0 * local * groups * iterations;
}

void record_peak_fma(Graph& graph, const Buffer& y, std::uint32_t local, std::uint32_t groups,
                     std::uint32_t iterations, float seed);

}  // namespace oanet::rt
