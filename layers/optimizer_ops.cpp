#include "layers/optimizer_ops.h"

#include <algorithm>

#include "base/error.h"

namespace oanet::layers {

void record_finite_check(const Recorder& rec, rt::BufferRange gradients, std::uint64_t count,
                         rt::BufferRange flag) {
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  rec.graph().fill(flag, 0, "clear_nan_flag");
  // Each invocation strides over the arena; a few hundred groups saturate any device.
  const std::uint32_t groups = std::clamp<std::uint32_t>(rt::groups_for(count, wg), 1, 512);
  rec.graph().dispatch({rt::shader_module(shaders::net::finite_check_forward), {wg, 1, 1}, {}},
                       {rt::reads(gradients), rt::read_writes(flag)},
                       static_cast<std::uint32_t>(count), {groups, 1, 1}, "nan_guard");
}

void record_adam(const Recorder& rec, rt::BufferRange parameters, rt::BufferRange gradients,
                 rt::BufferRange m, rt::BufferRange v, rt::BufferRange hyper,
                 rt::BufferRange flag, std::uint64_t count) {
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  for (const rt::BufferRange& arena : {parameters, gradients, m, v})
    OANET_CHECK(arena.offset % 16 == 0, "adam: the arenas are read in quads and must be 16-byte "
                "aligned; one starts at byte ", arena.offset);
  // One invocation per quad, and one more for the elements past the last quad.
  const std::uint64_t invocations = count / 4 + 1;
  rec.graph().dispatch({rt::shader_module(shaders::net::adam_step), {wg, 1, 1}, {}},
                       {rt::read_writes(parameters), rt::reads(gradients), rt::read_writes(m),
                        rt::read_writes(v), rt::reads(hyper), rt::reads(flag)},
                       static_cast<std::uint32_t>(count), Recorder::fold_groups(invocations, wg),
                       "adam");
}

}  // namespace oanet::layers
