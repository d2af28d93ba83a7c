#include "runtime/pipeline_cache.h"

#include <algorithm>
#include <functional>
#include <map>
#include <tuple>

#include "runtime/errors.h"

namespace oanet::rt {
namespace {

// SPIR-V: OpDecorate = 71 (target, decoration, value), decoration Binding = 33; OpVariable = 59
// (type, id, storage class), storage class UniformConstant = 0. Bindings are dense from 0 in our
// shaders, and their only UniformConstant variables are texel buffers.
ShaderBindings read_bindings(const std::uint32_t* words, std::size_t count) {
  std::map<std::uint32_t, std::uint32_t> binding_of;  // variable id -> binding
  std::map<std::uint32_t, std::uint32_t> class_of;    // variable id -> storage class
  for (std::size_t i = 5; i < count;) {
    const std::uint32_t op = words[i] & 0xffffu, length = words[i] >> 16;
    if (length == 0 || i + length > count) break;
    if (op == 71 && length >= 4 && words[i + 2] == 33) binding_of[words[i + 1]] = words[i + 3];
    if (op == 59 && length >= 4) class_of[words[i + 2]] = words[i + 3];
    i += length;
  }
  ShaderBindings bindings;
  for (const auto& [variable, binding] : binding_of) {
    bindings.count = std::max(bindings.count, binding + 1);
    const auto storage = class_of.find(variable);
    if (storage != class_of.end() && storage->second == 0 && binding < 32)
      bindings.texel_mask |= 1u << binding;
  }
  return bindings;
}

ShaderBindings read_bindings(const shaders::ShaderModule& binary) {
  return read_bindings(binary.words, binary.size_bytes / 4);
}

// The bindings whose buffer block holds 16-bit floats (float16_t or f16vec* runtime arrays, the
// modules that store float16 maps): variable -> pointer (OpTypePointer = 32: id, class, type) -> block
// (OpTypeStruct = 30) -> its first member, a runtime array (OpTypeRuntimeArray = 29) of floats
// (OpTypeFloat = 22: id, width) or of float vectors (OpTypeVector = 23: id, component, count).
std::uint32_t read_float16_bindings(const shaders::ShaderModule& binary) {
  const std::uint32_t* words = binary.words;
  const std::size_t count = binary.size_bytes / 4;
  std::map<std::uint32_t, std::uint32_t> binding_of, type_of, pointee, first_member, array_of,
      component_of, float_width;
  for (std::size_t i = 5; i < count;) {
    const std::uint32_t op = words[i] & 0xffffu, length = words[i] >> 16;
    if (length == 0 || i + length > count) break;
    const std::uint32_t* w = words + i;
    if (op == 71 && length >= 4 && w[2] == 33) binding_of[w[1]] = w[3];
    if (op == 59 && length >= 4) type_of[w[2]] = w[1];
    if (op == 32 && length >= 4) pointee[w[1]] = w[3];
    if (op == 30 && length >= 3) first_member[w[1]] = w[2];
    if (op == 29 && length >= 3) array_of[w[1]] = w[2];
    if (op == 23 && length >= 4) component_of[w[1]] = w[2];
    if (op == 22 && length >= 3) float_width[w[1]] = w[2];
    i += length;
  }
  const auto at = [](const std::map<std::uint32_t, std::uint32_t>& m, std::uint32_t key) {
    const auto it = m.find(key);
    return it == m.end() ? 0u : it->second;
  };
  std::uint32_t mask = 0;
  for (const auto& [variable, binding] : binding_of) {
    const std::uint32_t array = at(first_member, at(pointee, at(type_of, variable)));
    std::uint32_t element = at(array_of, array);
    if (component_of.count(element)) element = component_of[element];
    if (binding < 32 && at(float_width, element) == 16) mask |= 1u << binding;
  }
  return mask;
}

}  // namespace

VkDescriptorType descriptor_type(std::uint32_t texel_mask, std::uint32_t binding) {
  return (texel_mask >> binding & 1u) ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                      : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

bool PipelineCache::KeyLess::operator()(const KernelSpec& a, const KernelSpec& b) const {
  if (a.shader != b.shader) return std::less<const ShaderModule*>{}(a.shader, b.shader);
  return std::tie(a.local_size, a.constants) < std::tie(b.local_size, b.constants);
}

PipelineCache::PipelineCache(VkDevice device, const DeviceInfo& info, bool push_descriptors)
    : device_(device),
      info_(info),
      push_descriptors_(push_descriptors),
      push_bytes_(std::min<std::uint32_t>(info.max_push_constants_bytes, 128)) {}

PipelineCache::~PipelineCache() {
  for (auto& [spec, p] : pipelines_) vkDestroyPipeline(device_, p.pipeline, nullptr);
  for (auto& [n, l] : layouts_) {
    vkDestroyPipelineLayout(device_, l.layout, nullptr);
    vkDestroyDescriptorSetLayout(device_, l.set_layout, nullptr);
  }
}

const PipelineCache::Layout& PipelineCache::layout_for(ShaderBindings bindings) {
  auto found = layouts_.find(bindings);
  if (found != layouts_.end()) return found->second;
  std::vector<VkDescriptorSetLayoutBinding> entries(bindings.count);
  for (std::uint32_t b = 0; b < bindings.count; ++b)
    entries[b] = {b, descriptor_type(bindings.texel_mask, b), 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.flags = push_descriptors_ ? VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR : 0;
  set_info.bindingCount = bindings.count;
  set_info.pBindings = entries.data();
  Layout layout;
  vk_check(vkCreateDescriptorSetLayout(device_, &set_info, nullptr, &layout.set_layout),
           "vkCreateDescriptorSetLayout");
  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_};
  VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  info.setLayoutCount = 1;
  info.pSetLayouts = &layout.set_layout;
  info.pushConstantRangeCount = 1;
  info.pPushConstantRanges = &push;
  vk_check(vkCreatePipelineLayout(device_, &info, nullptr, &layout.layout), "vkCreatePipelineLayout");
  return layouts_.emplace(bindings, layout).first->second;
}

const Pipeline& PipelineCache::get(const KernelSpec& spec) {
  auto found = pipelines_.find(spec);
  if (found != pipelines_.end()) return found->second;
  const shaders::ShaderModule& binary = *spec.shader;
  const auto& ls = spec.local_size;
  const std::uint64_t invocations = std::uint64_t{ls[0]} * ls[1] * ls[2];
  for (int i = 0; i < 3; ++i)
    OANET_CHECK(ls[i] >= 1 && ls[i] <= info_.max_workgroup_size[i], "kernel ", binary.name,
                ": local size ", ls[0], "x", ls[1], "x", ls[2], " exceeds maxComputeWorkGroupSize[",
                i, "] = ", info_.max_workgroup_size[i], " of ", info_.name);
  OANET_CHECK(invocations <= info_.max_workgroup_invocations, "kernel ", binary.name, ": local size ",
              ls[0], "x", ls[1], "x", ls[2], " exceeds maxComputeWorkGroupInvocations = ",
              info_.max_workgroup_invocations, " of ", info_.name);

  Pipeline p;
  p.name = binary.name;
  const ShaderBindings bindings = read_bindings(binary);
  p.binding_count = bindings.count;
  p.texel_bindings = bindings.texel_mask;
  p.float16_bindings = read_float16_bindings(binary);
  const Layout& layout = layout_for(bindings);
  p.layout = layout.layout;
  p.set_layout = layout.set_layout;

  std::vector<std::uint32_t> values = {ls[0], ls[1], ls[2]};
  values.insert(values.end(), spec.constants.begin(), spec.constants.end());
  std::vector<VkSpecializationMapEntry> entries(values.size());
  for (std::uint32_t i = 0; i < values.size(); ++i) entries[i] = {i, i * 4, 4};
  VkSpecializationInfo special{static_cast<std::uint32_t>(entries.size()), entries.data(),
                               values.size() * 4, values.data()};

  VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  module_info.codeSize = binary.size_bytes;
  module_info.pCode = binary.words;
  VkShaderModule module = VK_NULL_HANDLE;
  vk_check(vkCreateShaderModule(device_, &module_info, nullptr, &module), "vkCreateShaderModule");
  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = &special;
  info.layout = p.layout;
  const VkResult result =
      vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &info, nullptr, &p.pipeline);
  vkDestroyShaderModule(device_, module, nullptr);
  vk_check(result, "vkCreateComputePipelines");
  return pipelines_.emplace(spec, p).first->second;
}

}  // namespace oanet::rt
