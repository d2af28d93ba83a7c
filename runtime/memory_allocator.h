// Sub-allocates Buffers from a few large VkDeviceMemory blocks, one VkBuffer per block, first fit
// with coalescing free lists. Offsets are aligned to the device's minStorageBufferOffsetAlignment and
// nonCoherentAtomSize, so every Buffer can be bound and flushed as is.
//
// Memory type choice, per BufferUsage:
//   Device:     device-local; also host-visible+coherent where the device is integrated or a CPU
//               (direct mapping, no staging). Discrete GPUs get plain device-local memory and go
//               through staging copies (Context::upload/download).
//   HostShared: host-visible+coherent, preferring device-local on UMA devices.
#pragma once
#include <cstdint>
#include <map>
#include <vector>

#include "runtime/buffer.h"
#include "runtime/device_info.h"
#include "runtime/fault_injection.h"
#include "runtime/vulkan_api.h"

namespace oanet::rt {

struct AllocatorOptions {
  std::uint64_t block_bytes = 64ull << 20;  // larger requests get a block of their own
  bool force_staging = false;  // Device buffers are never mapped (tests the discrete-GPU path)
  // One line on stderr per new block with the device memory held in all (tools/soak.sh samples
  // it: blocks are never returned, so the last line is the current figure).
  bool trace = false;
};

struct AllocatorStats {
  std::uint32_t blocks = 0;            // live vkAllocateMemory allocations
  std::uint64_t block_bytes = 0;       // their total size
  std::uint64_t allocated_bytes = 0;   // handed out to live Buffers (after alignment)
  std::uint32_t live_buffers = 0;
};

class MemoryAllocator {
 public:
  // |faults| (optional, must outlive the allocator) may fail a block allocation on purpose.
  MemoryAllocator(VkPhysicalDevice physical, VkDevice device, const DeviceInfo& info,
                  AllocatorOptions options, FaultInjector* faults = nullptr);
  ~MemoryAllocator();
  MemoryAllocator(const MemoryAllocator&) = delete;
  MemoryAllocator& operator=(const MemoryAllocator&) = delete;

  // Throws OutOfDeviceMemory naming |bytes| and the heap when the device cannot provide it.
  Buffer allocate(std::uint64_t bytes, BufferUsage usage);
  // Whether Device buffers are host-mapped (true on lavapipe unless force_staging).
  bool device_memory_mapped() const { return device_mapped_; }
  std::uint64_t alignment() const { return alignment_; }
  AllocatorStats stats() const;

 private:
  friend class Buffer;
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkBuffer buffer = VK_NULL_HANDLE;
    std::uint64_t size = 0;
    BufferUsage usage = BufferUsage::Device;
    void* mapped = nullptr;
    std::map<std::uint64_t, std::uint64_t> free;  // offset -> size, coalesced
    std::map<std::uint64_t, std::uint64_t> used;  // offset -> size
  };
  void free(std::uint32_t block, std::uint64_t offset);
  std::uint32_t memory_type_for(BufferUsage usage, const VkMemoryRequirements& req) const;
  std::uint32_t create_block(std::uint64_t bytes, BufferUsage usage);
  bool try_place(std::uint32_t block, std::uint64_t bytes, std::uint64_t* offset);
  Buffer make_buffer(std::uint32_t block, std::uint64_t offset, std::uint64_t bytes);

  VkPhysicalDevice physical_;
  VkDevice device_;
  DeviceInfo info_;
  AllocatorOptions options_;
  FaultInjector* faults_ = nullptr;
  VkPhysicalDeviceMemoryProperties memory_{};
  std::uint64_t alignment_ = 16;
  bool device_mapped_ = false;
  std::vector<Block> blocks_;  // a freed block stays (empty) for reuse
};

}  // namespace oanet::rt
