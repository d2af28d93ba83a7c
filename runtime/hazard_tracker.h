// Decides where a command graph needs a pipeline barrier. It remembers every buffer range accessed
// since the last barrier; a new command that writes a range overlapping an earlier read or write
// (WAR, WAW), or reads a range overlapping an earlier write (RAW), needs a barrier first.
// Read-after-read and disjoint ranges need none. Pure bookkeeping, no Vulkan calls: tested alone.
#pragma once
#include <cstdint>
#include <vector>

#include "runtime/vulkan_api.h"

namespace oanet::rt {

struct RangeAccess {
  VkBuffer buffer = VK_NULL_HANDLE;
  std::uint64_t begin = 0, end = 0;  // absolute byte offsets in |buffer|
  bool write = false;
};

class HazardTracker {
 public:
  // True when |accesses| (one command's) conflict with an access since the last barrier.
  bool needs_barrier(const std::vector<RangeAccess>& accesses) const;
  // Records one command's accesses (after its barrier, if any).
  void record(const std::vector<RangeAccess>& accesses);
  // A barrier was emitted: everything before it is ordered and visible.
  void clear() { pending_.clear(); }
  bool has_pending_writes() const;

 private:
  std::vector<RangeAccess> pending_;
};

}  // namespace oanet::rt
