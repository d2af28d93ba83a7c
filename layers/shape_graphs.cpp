#include "layers/shape_graphs.h"

#include "base/error.h"

namespace oanet::layers {

ShapeGraphCache::ShapeGraphCache(std::size_t capacity) : capacity_(capacity) {
  OANET_CHECK(capacity > 0, "a shape graph cache must hold at least one shape");
}

ShapeGraphs& ShapeGraphCache::at(std::uint32_t batch, std::uint32_t points) {
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if ((*it)->batch == batch && (*it)->points == points) {
      entries_.splice(entries_.begin(), entries_, it);
      return *entries_.front();
    }
  }
  if (entries_.size() >= capacity_) entries_.pop_back();
  auto graphs = std::make_unique<ShapeGraphs>();
  graphs->batch = batch;
  graphs->points = points;
  entries_.push_front(std::move(graphs));
  return *entries_.front();
}

}  // namespace oanet::layers
