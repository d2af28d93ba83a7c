// Per-thread scratch buffers for the fast CPU network's transient maps (a layer's gradients, the
// chain's blocks, the pooling's double copies), kept between calls: after the first batch of a
// shape nothing is allocated, zeroed or faulted in again (which was 15% of a training step).
// Their contents are undefined when handed out: every user overwrites what it reads.
#pragma once
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace oanet::cpu {

// One buffer of at least |size| values, borrowed from this thread's pool for the lifetime of the
// object and returned to it at the end.
template <class T>
class Scratch {
 public:
  explicit Scratch(std::int64_t size) : buffer_(take(static_cast<std::size_t>(size))) {}
  ~Scratch() {
    if (buffer_) pool().push_back(std::move(buffer_));
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;

  T* data() { return buffer_->data(); }
  const T* data() const { return buffer_->data(); }
  void swap(Scratch& other) { buffer_.swap(other.buffer_); }

 private:
  using Buffer = std::unique_ptr<std::vector<T>>;
  static std::vector<Buffer>& pool() {
    thread_local std::vector<Buffer> free;
    return free;
  }
  // The smallest free buffer that holds |size|, else the largest (grown), else a new one.
  static Buffer take(std::size_t size) {
    std::vector<Buffer>& free = pool();
    auto pick = free.end();
    for (auto it = free.begin(); it != free.end(); ++it)
      if ((*it)->size() >= size && (pick == free.end() || (*it)->size() < (*pick)->size()))
        pick = it;
    if (pick == free.end())
      for (auto it = free.begin(); it != free.end(); ++it)
        if (pick == free.end() || (*it)->size() > (*pick)->size()) pick = it;
    Buffer buffer = std::make_unique<std::vector<T>>();
    if (pick != free.end()) {
      buffer = std::move(*pick);
      free.erase(pick);
    }
    if (buffer->size() < size) buffer->resize(size);
    return buffer;
  }

  Buffer buffer_;
};

}  // namespace oanet::cpu
