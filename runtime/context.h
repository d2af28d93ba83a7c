// The entry point of the runtime: one Vulkan instance, the selected device, its compute queue, the
// memory allocator and the pipeline cache. Everything else (Buffer, Graph) is created from a Context
// and must not outlive it.
//
//   rt::Context ctx;                                      // options from the environment
//   rt::Buffer x = ctx.allocate(n * sizeof(float));       // sub-allocated, no vkAllocateMemory
//   ctx.upload(x, host_values);                           // std::vector<float> / std::span
//   rt::Graph g(ctx);  ...  g.run();                      // runtime/graph.h
//   std::vector<float> y = ctx.download<float>(x);
//
// Environment: OANET_DEVICE=<index|name substring> picks the device (see `oanet devices`);
// OANET_VALIDATION=1 turns on VK_LAYER_KHRONOS_validation with synchronization validation (tests
// set ContextOptions::validation directly); OANET_FAULT injects a device fault
// (runtime/fault_injection.h); OANET_MEMORY_TRACE=1 prints the device memory held whenever it
// grows.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "runtime/buffer.h"
#include "runtime/device_info.h"
#include "runtime/fault_injection.h"
#include "runtime/instance.h"
#include "runtime/memory_allocator.h"
#include "runtime/pipeline_cache.h"
#include "runtime/vulkan_api.h"

namespace oanet::rt {

struct ContextOptions {
  bool validation = false;     // VK_LAYER_KHRONOS_validation + synchronization validation
  bool echo_validation = false;  // also print each validation message to stderr as it arrives
  std::string device;          // OANET_DEVICE syntax; empty: the best device type
  bool force_staging = false;  // never map Device buffers (tests the discrete-GPU upload path)
  bool disable_push_descriptors = false;  // use pooled descriptor sets (tests the fallback)
  std::uint64_t block_bytes = 64ull << 20;  // size of each memory block buffers come from
  // Tests: a maxStorageBufferRange below the device's (0: the device's), so the paths for
  // bindings too large for a device run on small shapes.
  std::uint32_t max_storage_buffer_range = 0;
  bool memory_trace = false;   // OANET_MEMORY_TRACE=1: a stderr line per new memory block
  std::string fault;           // OANET_FAULT syntax (runtime/fault_injection.h); empty: none

  // validation (echoed to stderr) from OANET_VALIDATION=1, device from OANET_DEVICE, fault from
  // OANET_FAULT, memory_trace from OANET_MEMORY_TRACE=1.
  static ContextOptions from_environment();
};

class Context {
 public:
  // Throws DeviceUnavailable (no loader, no driver, no device, OANET_DEVICE matches nothing).
  explicit Context(ContextOptions options = ContextOptions::from_environment());
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& device() const { return info_; }
  const ContextOptions& options() const { return options_; }

  // A buffer of |bytes| bytes (contents undefined). Throws OutOfDeviceMemory naming the heap.
  Buffer allocate(std::uint64_t bytes, BufferUsage usage = BufferUsage::Device);
  template <class T>
  Buffer allocate_array(std::uint64_t count, BufferUsage usage = BufferUsage::Device) {
    return allocate(count * sizeof(T), usage);
  }

  // Host <-> buffer copies, synchronous. Mapped memory is copied directly; otherwise through a
  // temporary staging buffer and one submitted copy. Must not overlap a running Graph.
  void upload(const Buffer& dst, const void* data, std::uint64_t bytes, std::uint64_t offset = 0);
  void download(const Buffer& src, void* data, std::uint64_t bytes, std::uint64_t offset = 0);
  template <class T>
  void upload(const Buffer& dst, std::span<const T> values, std::uint64_t offset = 0) {
    upload(dst, values.data(), values.size_bytes(), offset);
  }
  template <class T>
  void upload(const Buffer& dst, const std::vector<T>& values, std::uint64_t offset = 0) {
    upload(dst, values.data(), values.size() * sizeof(T), offset);
  }
  template <class T>
  std::vector<T> download(const Buffer& src) {
    std::vector<T> values(src.size_bytes() / sizeof(T));
    download(src, values.data(), values.size() * sizeof(T));
    return values;
  }

  // Validation: active only when asked and the layer is installed.
  bool validation_active() const { return instance_.validation_active(); }
  ValidationLog& validation_log() { return instance_.validation_log(); }

  AllocatorStats memory_stats() const { return allocator_->stats(); }
  bool device_memory_mapped() const { return allocator_->device_memory_mapped(); }
  bool uses_push_descriptors() const { return push_descriptor_ != nullptr; }

  // Runtime internals (Graph and friends).
  VkDevice vk_device() const { return device_; }
  PipelineCache& pipelines() { return *pipelines_; }
  PFN_vkCmdPushDescriptorSetKHR push_descriptor_fn() const { return push_descriptor_; }
  VkCommandBuffer allocate_command_buffer();
  void free_command_buffer(VkCommandBuffer cmd);
  // Submits |cmd| (already ended) and blocks until the device finished it. Throws DeviceLost
  // when the device is (or was earlier) lost, VulkanError when the submission fails.
  void submit_and_wait(VkCommandBuffer cmd);

 private:
  void create_device();
  void copy_through_staging(const Buffer& device_buffer, std::uint64_t offset,
                            const Buffer& staging, std::uint64_t bytes, bool to_device);

  ContextOptions options_;
  Instance instance_;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  DeviceInfo info_;
  VkDevice device_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  PFN_vkCmdPushDescriptorSetKHR push_descriptor_ = nullptr;
  FaultInjector faults_;
  bool lost_ = false;
  std::unique_ptr<MemoryAllocator> allocator_;
  std::unique_ptr<PipelineCache> pipelines_;
};

}  // namespace oanet::rt
