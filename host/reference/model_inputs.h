// One batch converted to the reference's scalar type and layouts.
#pragma once
#include <cstdint>
#include <vector>

#include "host/core/model_api.h"
#include "host/core/pair_frames.h"

namespace oanet::reference {

template <class T>
struct ModelInputs {
  std::int64_t batch = 0;          // B
  std::int64_t points = 0;         // N
  std::int64_t side_channels = 0;  // s
  std::vector<T> xs;        // B×N×4 (x1, y1, x2, y2): the eight-point step's and episym's input
  std::vector<T> ys;        // B×N ground-truth episym distance
  std::vector<T> features;  // B×(4+s)×N: [x1, y1, x2, y2, sides] as channels, the stage-0 input
  std::vector<T> virt;      // B×400×4 virtual correspondences
  std::vector<T> e_gt;      // B×9 ground-truth E, unit norm, row-major
  std::vector<PairFrames> frames;  // fundamental mode: B entries (Batch::frames), else empty

  // Throws oanet::Error naming the field whose size does not match B, N and s.
  static ModelInputs from_batch(const Batch& batch);
};

}  // namespace oanet::reference
