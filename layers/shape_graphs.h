// The command graphs recorded for one batch shape (B, N), and a bounded most-recently-used cache
// of them per network. Every shape's graphs are recorded over the same capacity buffers, so a
// graph is a cheap host object (command buffers, descriptor sets): keeping a few per shape lets
// training, whose every batch has its own N, replay a shape seen before without recording.
#pragma once
#include <cstdint>
#include <list>
#include <memory>

#include "host/core/config.h"
#include "layers/recorder.h"
#include "runtime/graph.h"

namespace oanet::layers {

struct ShapeGraphs {
  std::uint32_t batch = 0, points = 0;  // the shape they were recorded at
  std::unique_ptr<rt::Graph> eval, train_forward, train;
  LossConfig train_loss;    // what |train| baked into its push constants
  LayerMarks train_marks;   // |train|'s layers, for the profile
  rt::Graph* last = nullptr;  // the one of these that ran last
};

class ShapeGraphCache {
 public:
  // Keeps the graphs of the |capacity| (≥ 1) most recently used shapes.
  explicit ShapeGraphCache(std::size_t capacity);

  // The graphs of (batch, points), made the most recently used; empty ones for a shape not held
  // (the least recently used shape's graphs are dropped to make room).
  ShapeGraphs& at(std::uint32_t batch, std::uint32_t points);
  std::size_t size() const { return entries_.size(); }

 private:
  std::size_t capacity_;
  std::list<std::unique_ptr<ShapeGraphs>> entries_;  // most recently used first
};

}  // namespace oanet::layers
