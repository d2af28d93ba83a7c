#include "runtime/buffer.h"

#include <utility>

#include "base/error.h"
#include "runtime/memory_allocator.h"

namespace oanet::rt {

Buffer::~Buffer() { release(); }

Buffer::Buffer(Buffer&& other) noexcept { *this = std::move(other); }

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    release();
    allocator_ = std::exchange(other.allocator_, nullptr);
    block_ = other.block_;
    vk_buffer_ = std::exchange(other.vk_buffer_, VK_NULL_HANDLE);
    offset_ = other.offset_;
    size_ = std::exchange(other.size_, 0);
    usage_ = other.usage_;
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

void Buffer::release() {
  if (allocator_) allocator_->free(block_, offset_);
  allocator_ = nullptr;
}

BufferRange whole(const Buffer& buffer) { return {&buffer, 0, buffer.size_bytes()}; }

BufferRange range(const Buffer& buffer, std::uint64_t offset, std::uint64_t size) {
  OANET_CHECK(offset + size <= buffer.size_bytes(), "buffer range [", offset, ", ", offset + size,
              ") lies outside a buffer of ", buffer.size_bytes(), " bytes");
  return {&buffer, offset, size};
}

BufferRange float_range(const Buffer& buffer, std::uint64_t first, std::uint64_t count) {
  return element_range(buffer, Element::kFloat32, first, count);
}

BufferRange element_range(const Buffer& buffer, Element element, std::uint64_t first,
                          std::uint64_t count) {
  BufferRange r = range(buffer, first * element_bytes(element), count * element_bytes(element));
  r.element = element;
  return r;
}

std::uint32_t element_bytes(Element element) { return element == Element::kFloat16 ? 2 : 4; }

const char* element_name(Element element) {
  return element == Element::kFloat16 ? "float16" : "float32";
}

}  // namespace oanet::rt
