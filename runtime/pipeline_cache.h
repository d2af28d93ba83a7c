// One VkPipeline per KernelSpec (shader + specialization constants), created on first use and kept
// for the context's lifetime. All pipelines with the same bindings (their number, and which are
// uniform texel buffers rather than storage buffers) share one descriptor-set layout and pipeline
// layout; the layout's push-constant range is the device's maxPushConstantsSize capped at 128
// bytes (the portable minimum), and a shader's bindings are read from its SPIR-V, so a dispatch
// with the wrong number of bindings is an error, not a crash.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "runtime/device_info.h"
#include "runtime/kernel.h"
#include "runtime/vulkan_api.h"

namespace oanet::rt {

struct Pipeline {
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  std::uint32_t binding_count = 0;
  std::uint32_t texel_bindings = 0;  // bit b: binding b is a uniform texel buffer
  std::uint32_t float16_bindings = 0;   // bit b: binding b is a storage buffer of float16 elements
  const char* name = "";
};

// A shader's bindings, from its SPIR-V: dense from 0, each a storage buffer or (a variable in the
// UniformConstant storage class: samplerBuffer) a uniform texel buffer.
struct ShaderBindings {
  std::uint32_t count = 0;
  std::uint32_t texel_mask = 0;
  auto operator<=>(const ShaderBindings&) const = default;
};

// The descriptor type of |binding| where the texel bindings are |texel_mask|.
VkDescriptorType descriptor_type(std::uint32_t texel_mask, std::uint32_t binding);

class PipelineCache {
 public:
  PipelineCache(VkDevice device, const DeviceInfo& info, bool push_descriptors);
  ~PipelineCache();
  PipelineCache(const PipelineCache&) = delete;
  PipelineCache& operator=(const PipelineCache&) = delete;

  // The pipeline of |spec|, created on first use. Throws when the local size exceeds the device's
  // workgroup limits (the message names the shader and the limit).
  const Pipeline& get(const KernelSpec& spec);
  std::uint32_t push_constant_bytes() const { return push_bytes_; }
  std::size_t size() const { return pipelines_.size(); }

 private:
  struct Layout {
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
  };
  const Layout& layout_for(ShaderBindings bindings);
  struct KeyLess {
    bool operator()(const KernelSpec& a, const KernelSpec& b) const;
  };

  VkDevice device_;
  DeviceInfo info_;
  bool push_descriptors_;
  std::uint32_t push_bytes_;
  std::map<ShaderBindings, Layout> layouts_;
  std::map<KernelSpec, Pipeline, KeyLess> pipelines_;
};

}  // namespace oanet::rt
