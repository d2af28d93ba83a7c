#include "layers/recorder.h"

#include <algorithm>

namespace oanet::layers {

namespace {

std::uint32_t floor_power_of_two(std::uint32_t v) {
  std::uint32_t p = 1;
  while (p * 2 <= v) p *= 2;
  return p;
}

}  // namespace

KernelTuning tuning_for(const rt::DeviceInfo& device) {
  KernelTuning t;
  const std::uint32_t invocations = std::max<std::uint32_t>(device.max_workgroup_invocations, 64);
  const std::uint32_t max_x = std::max<std::uint32_t>(device.max_workgroup_size[0], 64);
  const std::uint32_t limit = floor_power_of_two(std::min(invocations, max_x));
  // Reductions: on GPUs 64 keeps two sums of a vec4 tree in 1 KiB of shared memory and gives
  // enough parallel rows; larger groups only help very long rows. On CPU devices one subgroup:
  // there a barrier switches between the subgroups of a workgroup, and the reduction kernels ran
  // 2-3x faster at 8 (lavapipe's subgroup) than at 64 (docs/PERFORMANCE.md).
  const std::uint32_t s = device.subgroup_size;
  const bool one_subgroup = device.type == VK_PHYSICAL_DEVICE_TYPE_CPU && s >= 4 && s <= 64 &&
                            (s & (s - 1)) == 0;
  t.reduce_wg = std::min<std::uint32_t>(one_subgroup ? s : 64, limit);
  t.elementwise_wg = std::min<std::uint32_t>(256, limit);
  t.texels = device.type == VK_PHYSICAL_DEVICE_TYPE_CPU && device.max_texel_buffer_elements > 0;
  t.transpose_tile = 16;
  t.transpose_blocks = device.type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  while (t.transpose_tile * t.transpose_tile > invocations) t.transpose_tile /= 2;
  const std::uint32_t per_invocation = 45 * 8 + 4;  // 45 float pairs and a count
  t.gram_wg = std::min<std::uint32_t>(64, limit);
  while (t.gram_wg > 1 && t.gram_wg * per_invocation > device.max_shared_memory_bytes) {
    t.gram_wg /= 2;
  }
  return t;
}

void Recorder::matmul(const rt::MatmulOp& op, rt::BufferRange a, rt::BufferRange b,
                      rt::BufferRange c) const {
  rt::record_matmul(graph_, op, a, b, c,
                    tuning_.matmul ? &tuning_.matmul->config_for(op) : nullptr);
}

bool Recorder::texels_for(std::initializer_list<rt::BufferRange> maps) const {
  const rt::DeviceInfo& device = graph_.context().device();
  const bool half = std::any_of(maps.begin(), maps.end(), [](const rt::BufferRange& m) {
    return m.element == rt::Element::kFloat16;
  });
  return (tuning_.texels || half) &&
         std::all_of(maps.begin(), maps.end(),
                     [&](const rt::BufferRange& m) { return rt::texel_bindable(m, device); });
}

rt::Groups Recorder::fold_groups(std::uint64_t n, std::uint32_t wg) {
  const std::uint64_t groups = std::max<std::uint64_t>(1, (n + wg - 1) / wg);
  const std::uint64_t x = std::min<std::uint64_t>(groups, 65535);
  const std::uint64_t y = (groups + x - 1) / x;
  return {static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), 1};
}

void Recorder::mark(std::string name) const {
  if (marks_) marks_->starts.emplace_back(std::move(name), graph_.node_count() - marks_->host_steps);
}

void Recorder::host_step(std::function<void()> step, std::vector<rt::Binding> access,
                         std::string label) const {
  graph_.host_step(std::move(step), std::move(access), std::move(label));
  if (marks_) ++marks_->host_steps;
}

std::vector<std::pair<std::string, double>> LayerMarks::sum(
    const std::vector<rt::NodeTiming>& t) const {
  std::vector<std::pair<std::string, double>> out;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const std::size_t end = i + 1 < starts.size() ? starts[i + 1].second : t.size();
    double ms = 0;
    for (std::size_t n = starts[i].second; n < end && n < t.size(); ++n) ms += t[n].milliseconds;
    out.emplace_back(starts[i].first, ms);
  }
  return out;
}

}  // namespace oanet::layers
