// Device buffers. A Buffer is a sub-range of one large block owned by the context's allocator
// (runtime/memory_allocator.h): allocating a tensor never calls vkAllocateMemory, and destroying the
// Buffer returns its range to the block. Move-only; must not outlive its Context.
#pragma once
#include <cstdint>

#include "runtime/vulkan_api.h"

namespace oanet::rt {

class MemoryAllocator;

enum class BufferUsage {
  // Read and written by kernels. Device-local; host-mapped only where device memory is host
  // visible (lavapipe, integrated GPUs). The host reaches it through Context::upload/download.
  Device,
  // Also read or written by the host between graph segments (HostStep) or every replay (inputs,
  // eight-point results): always host-visible and mapped, so no staging copy is ever needed.
  HostShared,
};

class Buffer {
 public:
  Buffer() = default;
  ~Buffer();
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  bool valid() const { return allocator_ != nullptr; }
  std::uint64_t size_bytes() const { return size_; }
  BufferUsage usage() const { return usage_; }
  // The host address of byte 0, or nullptr when the memory is not mapped (discrete GPUs).
  void* mapped() const { return mapped_; }

  // Runtime internals: the block's VkBuffer and this buffer's byte offset in it.
  VkBuffer vk_buffer() const { return vk_buffer_; }
  std::uint64_t block_offset() const { return offset_; }

 private:
  friend class MemoryAllocator;
  void release();

  MemoryAllocator* allocator_ = nullptr;
  std::uint32_t block_ = 0;
  VkBuffer vk_buffer_ = VK_NULL_HANDLE;
  std::uint64_t offset_ = 0;
  std::uint64_t size_ = 0;
  BufferUsage usage_ = BufferUsage::Device;
  void* mapped_ = nullptr;
};

// How a range's bytes are read as numbers: float32, or float16 (IEEE binary16). A texel binding's view format follows it (RGBA32F or RGBA16F quads), and a
// storage binding must declare the same element type (runtime/graph.h checks both).
enum class Element : std::uint8_t { kFloat32, kFloat16 };
std::uint32_t element_bytes(Element element);  // 4 or 2
const char* element_name(Element element);     // "float32" or "float16"

// Bytes [offset, offset + size) of a Buffer: what a kernel binding or a copy sees.
struct BufferRange {
  const Buffer* buffer = nullptr;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  Element element = Element::kFloat32;
  std::uint64_t count() const { return size / element_bytes(element); }  // whole elements
};

// The whole buffer, or |size| bytes from |offset|.
BufferRange whole(const Buffer& buffer);
BufferRange range(const Buffer& buffer, std::uint64_t offset, std::uint64_t size);
// |count| floats from float index |first| (a convenience for float tensors).
BufferRange float_range(const Buffer& buffer, std::uint64_t first, std::uint64_t count);
// |count| elements of |element| from element index |first|.
BufferRange element_range(const Buffer& buffer, Element element, std::uint64_t first,
                          std::uint64_t count);

}  // namespace oanet::rt
