#include "tools/cli/device_ceiling.h"

#include <algorithm>

#include "backends/bench_inputs.h"
#include "runtime/graph.h"
#include "runtime/peak_fma.h"

namespace oanet::cli {

double device_ceiling_gflops(rt::Context& ctx, int repeats) {
  const std::uint32_t local = std::min<std::uint32_t>(64, ctx.device().max_workgroup_invocations);
  const std::uint32_t groups = 256, iterations = 2048;
  rt::Buffer y = ctx.allocate_array<float>(std::uint64_t{local} * groups);
  rt::Graph g(ctx);
  rt::record_peak_fma(g, y, local, groups, iterations, 1.0f);
  return rt::peak_fma_flops(local, groups, iterations) * 1e-9 /
         backends::median_seconds(repeats, [&] { g.run(); }).wall_s;
}

}  // namespace oanet::cli
