#include "runtime/memory_allocator.h"

#include <cstdio>
#include <numeric>

#include "runtime/errors.h"

namespace oanet::rt {
namespace {

constexpr VkMemoryPropertyFlags kDeviceLocal = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
constexpr VkMemoryPropertyFlags kMappable =
    VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;

std::uint64_t align_up(std::uint64_t value, std::uint64_t alignment) {
  return (value + alignment - 1) / alignment * alignment;
}

bool is_uma(VkPhysicalDeviceType type) {
  return type == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU || type == VK_PHYSICAL_DEVICE_TYPE_CPU;
}

}  // namespace

MemoryAllocator::MemoryAllocator(VkPhysicalDevice physical, VkDevice device,
                                 const DeviceInfo& info, AllocatorOptions options,
                                 FaultInjector* faults)
    : physical_(physical), device_(device), info_(info), options_(options), faults_(faults) {
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  alignment_ = std::lcm(std::lcm<std::uint64_t>(16, info.min_storage_buffer_offset_alignment),
                        info.non_coherent_atom_size);
  // Probe which type Device buffers get, to know whether they are mapped.
  VkMemoryRequirements any{};
  any.memoryTypeBits = ~0u;
  const std::uint32_t type = memory_type_for(BufferUsage::Device, any);
  device_mapped_ = !options_.force_staging &&
                   (memory_.memoryTypes[type].propertyFlags & kMappable) == kMappable;
}

MemoryAllocator::~MemoryAllocator() {
  for (Block& b : blocks_) {
    if (b.buffer) vkDestroyBuffer(device_, b.buffer, nullptr);
    if (b.memory) vkFreeMemory(device_, b.memory, nullptr);
  }
}

std::uint32_t MemoryAllocator::memory_type_for(BufferUsage usage,
                                               const VkMemoryRequirements& req) const {
  std::vector<VkMemoryPropertyFlags> preferences;
  if (usage == BufferUsage::Device) {
    if (is_uma(info_.type) && !options_.force_staging) preferences.push_back(kDeviceLocal | kMappable);
    preferences.push_back(kDeviceLocal);
    preferences.push_back(kMappable);
  } else {
    if (is_uma(info_.type)) preferences.push_back(kDeviceLocal | kMappable);
    preferences.push_back(kMappable | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    preferences.push_back(kMappable);
  }
  for (VkMemoryPropertyFlags wanted : preferences)
    for (std::uint32_t t = 0; t < memory_.memoryTypeCount; ++t)
      if ((req.memoryTypeBits & (1u << t)) &&
          (memory_.memoryTypes[t].propertyFlags & wanted) == wanted)
        return t;
  throw OutOfDeviceMemory(detail::concat(
      "device ", info_.name, " has no memory type for ",
      usage == BufferUsage::Device ? "device" : "host-shared",
      " buffers (memoryTypeBits 0x", std::hex, req.memoryTypeBits, ")"));
}

std::uint32_t MemoryAllocator::create_block(std::uint64_t bytes, BufferUsage usage) {
  const std::uint64_t size = std::max(options_.block_bytes, align_up(bytes, alignment_));
  if (info_.max_memory_allocation_bytes && size > info_.max_memory_allocation_bytes)
    throw OutOfDeviceMemory(detail::concat(
        "a buffer of ", bytes, " bytes exceeds the device's maxMemoryAllocationSize (",
        info_.max_memory_allocation_bytes, " bytes on ", info_.name, "); split the tensor"));
  Block block;
  block.size = size;
  block.usage = usage;
  VkBufferCreateInfo buffer_info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  buffer_info.size = size;
  buffer_info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                      VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  buffer_info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  vk_check(vkCreateBuffer(device_, &buffer_info, nullptr, &block.buffer), "vkCreateBuffer");
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device_, block.buffer, &req);
  const std::uint32_t type = memory_type_for(usage, req);
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = type;
  const bool injected = faults_ && faults_->allocation_fails();
  const VkResult result = injected ? VK_ERROR_OUT_OF_DEVICE_MEMORY
                                   : vkAllocateMemory(device_, &alloc, nullptr, &block.memory);
  if (result != VK_SUCCESS) {
    vkDestroyBuffer(device_, block.buffer, nullptr);
    const std::uint32_t heap = memory_.memoryTypes[type].heapIndex;
    throw OutOfDeviceMemory(detail::concat(
        "cannot allocate a memory block of ", req.size, " bytes (for a buffer of ", bytes,
        " bytes) from heap ", heap, " (", memory_.memoryHeaps[heap].size >> 20, " MiB) of ",
        info_.name, ": ", vk_result_name(result), injected ? " (" + faults_->describe() + ")" : "",
        "; free buffers or use smaller batches"));
  }
  vk_check(vkBindBufferMemory(device_, block.buffer, block.memory, 0), "vkBindBufferMemory");
  const bool map = (memory_.memoryTypes[type].propertyFlags & kMappable) == kMappable &&
                   !(usage == BufferUsage::Device && !device_mapped_);
  if (map) vk_check(vkMapMemory(device_, block.memory, 0, VK_WHOLE_SIZE, 0, &block.mapped), "vkMapMemory");
  block.free[0] = size;
  blocks_.push_back(std::move(block));
  return static_cast<std::uint32_t>(blocks_.size() - 1);
}

bool MemoryAllocator::try_place(std::uint32_t b, std::uint64_t bytes, std::uint64_t* offset) {
  Block& block = blocks_[b];
  for (auto it = block.free.begin(); it != block.free.end(); ++it) {
    if (it->second < bytes) continue;
    *offset = it->first;
    const std::uint64_t rest = it->second - bytes;
    block.free.erase(it);
    if (rest) block.free[*offset + bytes] = rest;
    block.used[*offset] = bytes;
    return true;
  }
  return false;
}

Buffer MemoryAllocator::allocate(std::uint64_t bytes, BufferUsage usage) {
  OANET_CHECK(bytes > 0, "cannot allocate an empty buffer (0 bytes)");
  const std::uint64_t size = align_up(bytes, alignment_);
  std::uint64_t offset = 0;
  for (std::uint32_t b = 0; b < blocks_.size(); ++b)
    if (blocks_[b].usage == usage && blocks_[b].memory && try_place(b, size, &offset)) {
      Buffer buffer = make_buffer(b, offset, bytes);
      buffer.usage_ = usage;
      return buffer;
    }
  const std::uint32_t b = create_block(size, usage);
  if (options_.trace) {
    const AllocatorStats now = stats();
    std::fprintf(stderr, "oanet-vk memory: new block of %llu bytes; %u blocks, %llu bytes\n",
                 static_cast<unsigned long long>(blocks_[b].size), now.blocks,
                 static_cast<unsigned long long>(now.block_bytes));
  }
  try_place(b, size, &offset);
  Buffer buffer = make_buffer(b, offset, bytes);
  buffer.usage_ = usage;
  return buffer;
}

Buffer MemoryAllocator::make_buffer(std::uint32_t b, std::uint64_t offset, std::uint64_t bytes) {
  Buffer buffer;
  buffer.allocator_ = this;
  buffer.block_ = b;
  buffer.vk_buffer_ = blocks_[b].buffer;
  buffer.offset_ = offset;
  buffer.size_ = bytes;
  buffer.mapped_ = blocks_[b].mapped ? static_cast<char*>(blocks_[b].mapped) + offset : nullptr;
  return buffer;
}

void MemoryAllocator::free(std::uint32_t b, std::uint64_t offset) {
  Block& block = blocks_[b];
  const auto used = block.used.find(offset);
  if (used == block.used.end()) return;
  std::uint64_t start = offset, size = used->second;
  block.used.erase(used);
  // Coalesce with the free neighbours on both sides.
  auto next = block.free.lower_bound(start);
  if (next != block.free.end() && next->first == start + size) {
    size += next->second;
    next = block.free.erase(next);
  }
  if (next != block.free.begin()) {
    auto prev = std::prev(next);
    if (prev->first + prev->second == start) {
      start = prev->first;
      size += prev->second;
      block.free.erase(prev);
    }
  }
  block.free[start] = size;
}

AllocatorStats MemoryAllocator::stats() const {
  AllocatorStats s;
  for (const Block& b : blocks_) {
    if (!b.memory) continue;
    ++s.blocks;
    s.block_bytes += b.size;
    for (const auto& [offset, size] : b.used) {
      s.allocated_bytes += size;
      ++s.live_buffers;
    }
  }
  return s;
}

}  // namespace oanet::rt
