#include "runtime/peak_fma.h"

#include "runtime_kernels.h"

namespace oanet::rt {

void record_peak_fma(Graph& graph, const Buffer& y, std::uint32_t local, std::uint32_t groups,
                     std::uint32_t iterations, float seed) {
  struct Push {
    std::uint32_t iterations;
    float seed;
  };
  graph.dispatch({shader_module(shaders::runtime::peak_fma), {local, 1, 1}}, {writes(y)},
                 Push{iterations, seed}, {groups});
}

}  // namespace oanet::rt
