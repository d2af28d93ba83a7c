#include "runtime/hazard_tracker.h"

#include <algorithm>

namespace oanet::rt {
namespace {

bool overlap(const RangeAccess& a, const RangeAccess& b) {
  return a.buffer == b.buffer && a.begin < b.end && b.begin < a.end;
}

}  // namespace

bool HazardTracker::needs_barrier(const std::vector<RangeAccess>& accesses) const {
  for (const RangeAccess& now : accesses)
    for (const RangeAccess& before : pending_)
      if ((now.write || before.write) && overlap(now, before)) return true;
  return false;
}

void HazardTracker::record(const std::vector<RangeAccess>& accesses) {
  pending_.insert(pending_.end(), accesses.begin(), accesses.end());
}

bool HazardTracker::has_pending_writes() const {
  return std::any_of(pending_.begin(), pending_.end(), [](const RangeAccess& a) { return a.write; });
}

}  // namespace oanet::rt
