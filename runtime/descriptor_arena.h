// Descriptor sets for devices without VK_KHR_push_descriptor: a chain of pools owned by one Graph,
// each holding kSetsPerPool sets. A graph is recorded once, so its sets live as long as it does and
// no pool is created per dispatch or per replay; a full pool chains a new one.
#pragma once
#include <cstdint>
#include <vector>

#include "runtime/vulkan_api.h"

namespace oanet::rt {

class DescriptorArena {
 public:
  static constexpr std::uint32_t kSetsPerPool = 64;
  static constexpr std::uint32_t kBuffersPerPool = kSetsPerPool * 8;  // of each descriptor type

  explicit DescriptorArena(VkDevice device) : device_(device) {}
  ~DescriptorArena();
  DescriptorArena(const DescriptorArena&) = delete;
  DescriptorArena& operator=(const DescriptorArena&) = delete;

  VkDescriptorSet allocate(VkDescriptorSetLayout layout);
  std::size_t pool_count() const { return pools_.size(); }

 private:
  void add_pool();
  VkDevice device_;
  std::vector<VkDescriptorPool> pools_;
};

}  // namespace oanet::rt
