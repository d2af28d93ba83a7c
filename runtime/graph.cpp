#include "runtime/graph.h"

#include <algorithm>
#include <cstring>

#include "runtime/errors.h"

namespace oanet::rt {
namespace {

constexpr VkPipelineStageFlags kDeviceStages =
    VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kDeviceWrites = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
constexpr VkAccessFlags kDeviceAccess = kDeviceWrites | VK_ACCESS_SHADER_READ_BIT |
                                        VK_ACCESS_TRANSFER_READ_BIT;

// One global memory barrier orders every earlier compute/transfer access before every later one.
// Per-buffer barriers would not be cheaper on the drivers we target, and a global one cannot
// miss a range.
void device_barrier(VkCommandBuffer cmd, VkPipelineStageFlags dst_stages, VkAccessFlags dst_access) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = kDeviceWrites;
  barrier.dstAccessMask = dst_access;
  vkCmdPipelineBarrier(cmd, kDeviceStages, dst_stages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

// One texel of a map's view: four elements (RGBA32F or RGBA16F).
std::uint64_t quad_bytes(Element element) { return 4 * element_bytes(element); }

// The whole quads that cover |bytes|.
std::uint64_t quads_covering(std::uint64_t bytes, Element element) {
  return (bytes + quad_bytes(element) - 1) / quad_bytes(element);
}

// The rules of a texel binding on |d|: its format readable, its start (in its VkBuffer) aligned,
// its quads within maxTexelBufferElements.
bool texel_format_readable(Element element, const DeviceInfo& d) {
  return d.max_texel_buffer_elements > 0 && (element == Element::kFloat32 || d.float16_texels);
}
bool texel_offset_aligned(std::uint64_t offset, const DeviceInfo& d) {
  return offset % d.min_texel_buffer_offset_alignment == 0;
}
bool texel_quads_fit(std::uint64_t bytes, Element element, const DeviceInfo& d) {
  return quads_covering(bytes, element) <= d.max_texel_buffer_elements;
}

}  // namespace

Graph::Graph(Context& context, GraphOptions options) : context_(context), options_(options) {
  if (!context_.uses_push_descriptors())
    descriptors_ = std::make_unique<DescriptorArena>(context_.vk_device());
}

Graph::~Graph() {
  for (Segment& s : segments_) context_.free_command_buffer(s.cmd);
  for (VkBufferView view : texel_views_) vkDestroyBufferView(context_.vk_device(), view, nullptr);
  if (query_pool_) vkDestroyQueryPool(context_.vk_device(), query_pool_, nullptr);
}

void Graph::check_storage_binding(const Resolved& b, const char* what, std::uint32_t binding,
                                  bool declared_float16) const {
  const DeviceInfo& d = context_.device();
  const Element declared = declared_float16 ? Element::kFloat16 : Element::kFloat32;
  OANET_CHECK(b.element == declared, what, ": binding ", binding, " is a storage buffer of ",
              element_name(declared), " but the range bound to it holds ", element_name(b.element),
              "; record the kernel's variant for ", element_name(b.element),
              " maps, or its texel twin");
  OANET_CHECK(b.offset % d.min_storage_buffer_offset_alignment == 0, what, ": binding offset ",
              b.offset, " is not a multiple of the device's minStorageBufferOffsetAlignment (",
              d.min_storage_buffer_offset_alignment,
              "); pass an element offset in the push constants instead");
  OANET_CHECK(b.size <= d.max_storage_buffer_range, what, ": binding of ", b.size,
              " bytes exceeds maxStorageBufferRange (", d.max_storage_buffer_range, " on ", d.name,
              "); split the tensor");
}

bool texel_bindable(const BufferRange& r, const DeviceInfo& d) {
  return texel_format_readable(r.element, d) &&
         texel_offset_aligned(r.buffer->block_offset() + r.offset, d) &&
         texel_quads_fit(r.size, r.element, d);
}

// The allocator aligns every buffer's offset and size to 16 bytes (runtime/memory_allocator.cpp),
// so a range rounded up to whole quads stays inside its buffer's allocation; hazards are then
// tracked on the rounded range, which is what the view exposes.
void Graph::create_texel_view(Resolved& b, const char* what, std::uint32_t binding) {
  const DeviceInfo& d = context_.device();
  OANET_CHECK(b.access == Access::Read, what, ": binding ", binding,
              " is a uniform texel buffer, which a kernel can only read");
  const bool half = b.element == Element::kFloat16;
  OANET_CHECK(texel_format_readable(b.element, d), what, ": ", d.name, " cannot read ",
              half ? "RGBA16F" : "RGBA32F", " uniform texel buffers");
  OANET_CHECK(texel_offset_aligned(b.offset, d), what, ": texel binding offset ", b.offset,
              " is not a multiple of the device's minTexelBufferOffsetAlignment (",
              d.min_texel_buffer_offset_alignment,
              "); where rt::texel_bindable says no, record the kernel's storage-buffer module");
  OANET_CHECK(texel_quads_fit(b.size, b.element, d), what, ": texel binding of ",
              quads_covering(b.size, b.element), " quads exceeds maxTexelBufferElements (",
              d.max_texel_buffer_elements, " on ", d.name,
              "); where rt::texel_bindable says no, record the storage-buffer module");
  b.size = quads_covering(b.size, b.element) * quad_bytes(b.element);
  VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  info.buffer = b.buffer;
  info.format = half ? VK_FORMAT_R16G16B16A16_SFLOAT : VK_FORMAT_R32G32B32A32_SFLOAT;
  info.offset = b.offset;
  info.range = b.size;
  vk_check(vkCreateBufferView(context_.vk_device(), &info, nullptr, &b.texels),
           "vkCreateBufferView");
  texel_views_.push_back(b.texels);
}

std::vector<Graph::Resolved> Graph::resolve(const std::vector<Binding>& bindings, const char* what) {
  std::vector<Resolved> resolved;
  for (const Binding& b : bindings) {
    OANET_CHECK(b.range.buffer && b.range.buffer->valid(), what, ": a binding names no buffer");
    OANET_CHECK(b.range.size > 0 && b.range.offset + b.range.size <= b.range.buffer->size_bytes(),
                what, ": range [", b.range.offset, ", ", b.range.offset + b.range.size,
                ") is empty or outside its buffer of ", b.range.buffer->size_bytes(), " bytes");
    resolved.push_back({b.range.buffer->vk_buffer(),
                        b.range.buffer->block_offset() + b.range.offset, b.range.size, b.access,
                        b.range.element});
  }
  return resolved;
}

void Graph::dispatch_bytes(const KernelSpec& kernel, std::vector<Binding> bindings,
                           const void* push, std::size_t push_bytes, Groups groups,
                           std::string label) {
  OANET_CHECK(!recorded_, "Graph::dispatch after the first run(): build a new graph instead");
  const Pipeline& pipeline = context_.pipelines().get(kernel);
  const DeviceInfo& d = context_.device();
  OANET_CHECK(bindings.size() == pipeline.binding_count, "kernel ", pipeline.name, " declares ",
              pipeline.binding_count, " bindings but the dispatch passes ", bindings.size());
  std::vector<Resolved> resolved = resolve(bindings, pipeline.name);
  for (std::uint32_t i = 0; i < resolved.size(); ++i) {
    if (pipeline.texel_bindings >> i & 1u) create_texel_view(resolved[i], pipeline.name, i);
    else
      check_storage_binding(resolved[i], pipeline.name, i, pipeline.float16_bindings >> i & 1u);
  }
  OANET_CHECK(push_bytes % 4 == 0 && push_bytes <= context_.pipelines().push_constant_bytes(),
              "kernel ", pipeline.name, ": push constants of ", push_bytes,
              " bytes must be a multiple of 4 and at most ",
              context_.pipelines().push_constant_bytes());
  const std::uint32_t counts[3] = {groups.x, groups.y, groups.z};
  for (int i = 0; i < 3; ++i)
    OANET_CHECK(counts[i] >= 1 && counts[i] <= d.max_workgroup_count[i], "kernel ", pipeline.name,
                ": workgroup count ", counts[i], " in dimension ", i,
                " is outside [1, maxComputeWorkGroupCount = ", d.max_workgroup_count[i], "]");
  Node node;
  node.kind = Kind::Dispatch;
  node.label = label.empty() ? pipeline.name : std::move(label);
  node.pipeline = &pipeline;
  node.bindings = std::move(resolved);
  node.push.resize(push_bytes);
  if (push_bytes) std::memcpy(node.push.data(), push, push_bytes);
  node.groups = groups;
  nodes_.push_back(std::move(node));
}

void Graph::copy(BufferRange src, BufferRange dst, std::string label) {
  OANET_CHECK(!recorded_, "Graph::copy after the first run(): build a new graph instead");
  OANET_CHECK(src.size == dst.size && src.size > 0, "Graph::copy: source of ", src.size,
              " bytes and destination of ", dst.size, " bytes must be equal and non-empty");
  Node node;
  node.kind = Kind::Copy;
  node.label = label.empty() ? "copy" : std::move(label);
  node.bindings = resolve({{src, Access::Read}, {dst, Access::Write}}, "Graph::copy");
  nodes_.push_back(std::move(node));
}

void Graph::fill(BufferRange dst, std::uint32_t word, std::string label) {
  OANET_CHECK(!recorded_, "Graph::fill after the first run(): build a new graph instead");
  OANET_CHECK(dst.offset % 4 == 0 && dst.size % 4 == 0 && dst.size > 0, "Graph::fill: offset ",
              dst.offset, " and size ", dst.size, " must be non-zero multiples of 4");
  Node node;
  node.kind = Kind::Fill;
  node.label = label.empty() ? "fill" : std::move(label);
  node.bindings = resolve({{dst, Access::Write}}, "Graph::fill");
  node.fill_word = word;
  nodes_.push_back(std::move(node));
}

void Graph::host_step(std::function<void()> step, std::vector<Binding> host_access,
                      std::string label) {
  OANET_CHECK(!recorded_, "Graph::host_step after the first run(): build a new graph instead");
  for (const Binding& b : host_access)
    OANET_CHECK(b.range.buffer && b.range.buffer->usage() == BufferUsage::HostShared,
                "host step ", label, ": the host can only access HostShared buffers "
                "(allocate them with BufferUsage::HostShared)");
  Node node;
  node.kind = Kind::HostStep;
  node.label = label.empty() ? "host step" : std::move(label);
  node.bindings = resolve(host_access, "host step");
  node.step = std::move(step);
  nodes_.push_back(std::move(node));
}

std::size_t Graph::segment_count() const {
  std::size_t segments = 1;
  for (const Node& n : nodes_) segments += n.kind == Kind::HostStep;
  return segments;
}

std::vector<RangeAccess> Graph::accesses_of(const Node& node) {
  std::vector<RangeAccess> accesses;
  for (const Resolved& b : node.bindings)
    accesses.push_back({b.buffer, b.offset, b.offset + b.size, b.access != Access::Read});
  return accesses;
}

void Graph::bind_descriptors(VkCommandBuffer cmd, const Node& node) {
  std::vector<VkDescriptorBufferInfo> infos;
  for (const Resolved& b : node.bindings) infos.push_back({b.buffer, b.offset, b.size});
  std::vector<VkWriteDescriptorSet> writes(infos.size());
  for (std::uint32_t i = 0; i < infos.size(); ++i) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = descriptor_type(node.pipeline->texel_bindings, i);
    if (node.bindings[i].texels) writes[i].pTexelBufferView = &node.bindings[i].texels;
    else writes[i].pBufferInfo = &infos[i];
  }
  const auto count = static_cast<std::uint32_t>(writes.size());
  if (context_.uses_push_descriptors()) {
    context_.push_descriptor_fn()(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, node.pipeline->layout, 0,
                                  count, writes.data());
    return;
  }
  const VkDescriptorSet set = descriptors_->allocate(node.pipeline->set_layout);
  for (auto& w : writes) w.dstSet = set;
  vkUpdateDescriptorSets(context_.vk_device(), count, writes.data(), 0, nullptr);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, node.pipeline->layout, 0, 1, &set,
                          0, nullptr);
}

void Graph::record_barrier_if_needed(VkCommandBuffer cmd, const Node& node) {
  const std::vector<RangeAccess> accesses = accesses_of(node);
  if (options_.emit_barriers && hazards_.needs_barrier(accesses)) {
    device_barrier(cmd, kDeviceStages, kDeviceAccess);
    hazards_.clear();
    ++hazard_barriers_;
  }
  hazards_.record(accesses);
}

void Graph::record_node(VkCommandBuffer cmd, const Node& node, std::uint32_t* query) {
  record_barrier_if_needed(cmd, node);
  if (query_pool_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, query_pool_, (*query)++);
  switch (node.kind) {
    case Kind::Dispatch:
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, node.pipeline->pipeline);
      bind_descriptors(cmd, node);
      if (!node.push.empty())
        vkCmdPushConstants(cmd, node.pipeline->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0,
                           static_cast<std::uint32_t>(node.push.size()), node.push.data());
      vkCmdDispatch(cmd, node.groups.x, node.groups.y, node.groups.z);
      break;
    case Kind::Copy: {
      const Resolved& src = node.bindings[0];
      const Resolved& dst = node.bindings[1];
      const VkBufferCopy region{src.offset, dst.offset, src.size};
      vkCmdCopyBuffer(cmd, src.buffer, dst.buffer, 1, &region);
      break;
    }
    case Kind::Fill: {
      const Resolved& dst = node.bindings[0];
      vkCmdFillBuffer(cmd, dst.buffer, dst.offset, dst.size, node.fill_word);
      break;
    }
    case Kind::HostStep:
      break;
  }
  if (query_pool_)
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, query_pool_, (*query)++);
}

void Graph::record() {
  const VkDevice device = context_.vk_device();
  const std::size_t timed = nodes_.size() - (segment_count() - 1);
  if (options_.profile && context_.device().timestamp_period_ns > 0 && timed > 0) {
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = static_cast<std::uint32_t>(2 * timed);
    vk_check(vkCreateQueryPool(device, &info, nullptr, &query_pool_), "vkCreateQueryPool");
  }
  std::uint32_t query = 0;
  auto begin_segment = [&] {
    Segment s;
    s.cmd = context_.allocate_command_buffer();
    s.first_query = query;
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    vk_check(vkBeginCommandBuffer(s.cmd, &begin), "vkBeginCommandBuffer");
    // Orders this segment after the previous submission (the previous segment or replay).
    device_barrier(s.cmd, kDeviceStages, kDeviceAccess);
    hazards_.clear();
    segments_.push_back(std::move(s));
  };
  auto end_segment = [&] {
    Segment& s = segments_.back();
    // Makes every device write visible to the host (host steps, Context::download).
    device_barrier(s.cmd, VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT | VK_ACCESS_HOST_WRITE_BIT);
    vk_check(vkEndCommandBuffer(s.cmd), "vkEndCommandBuffer");
  };
  begin_segment();
  for (const Node& node : nodes_) {
    if (node.kind == Kind::HostStep) {
      end_segment();
      segments_.back().host_step = node.step;
      begin_segment();
      continue;
    }
    // Before a segment's first timestamp: reset the queries it and the later segments write.
    if (query_pool_ && query == segments_.back().first_query)
      vkCmdResetQueryPool(segments_.back().cmd, query_pool_, query,
                          static_cast<std::uint32_t>(2 * timed) - query);
    record_node(segments_.back().cmd, node, &query);
    timed_labels_.push_back(node.label);
  }
  end_segment();
  recorded_ = true;
}

void Graph::run() {
  if (!recorded_) record();
  for (const Segment& s : segments_) {
    context_.submit_and_wait(s.cmd);
    if (s.host_step) s.host_step();
  }
}

std::vector<NodeTiming> median_timings(const std::vector<std::vector<NodeTiming>>& runs) {
  if (runs.empty()) return {};
  const std::vector<NodeTiming>& first = runs[0];
  for (const std::vector<NodeTiming>& run : runs)
    OANET_CHECK(run.size() == first.size(), "median_timings: a run of ", run.size(),
                " nodes against one of ", first.size());
  std::vector<NodeTiming> medians;
  for (std::size_t i = 0; i < first.size(); ++i) {
    std::vector<double> ms;
    for (const std::vector<NodeTiming>& run : runs) {
      OANET_CHECK(run[i].label == first[i].label, "median_timings: node ", i, " is ",
                  run[i].label, " in one run and ", first[i].label, " in another");
      ms.push_back(run[i].milliseconds);
    }
    std::nth_element(ms.begin(), ms.begin() + std::ptrdiff_t(ms.size() / 2), ms.end());
    medians.push_back({first[i].label, ms[ms.size() / 2]});
  }
  return medians;
}

std::vector<NodeTiming> Graph::timings() const {
  if (!query_pool_ || !recorded_) return {};
  std::vector<std::uint64_t> ticks(2 * timed_labels_.size());
  vk_check(vkGetQueryPoolResults(context_.vk_device(), query_pool_, 0,
                                 static_cast<std::uint32_t>(ticks.size()),
                                 ticks.size() * sizeof(std::uint64_t), ticks.data(),
                                 sizeof(std::uint64_t),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
           "vkGetQueryPoolResults");
  std::vector<NodeTiming> timings;
  const double ns = context_.device().timestamp_period_ns;
  for (std::size_t i = 0; i < timed_labels_.size(); ++i)
    timings.push_back({timed_labels_[i], double(ticks[2 * i + 1] - ticks[2 * i]) * ns * 1e-6});
  return timings;
}

}  // namespace oanet::rt
