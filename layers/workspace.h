// Scratch buffers shared by every layer of a network for one (B, N): what a layer needs only while
// its own kernels run (the activated conv input, recomputed in backward; per-sample weight
// gradients before their batch sum; the pooling embeddings; inner gradients). Sharing them bounds
// the memory of a training step to the stored activations plus one set of scratch; the graph's
// hazard tracking orders the reuse.
#pragma once
#include <cstdint>

#include "host/core/config.h"
#include "layers/feature_map.h"

namespace oanet::layers {

struct WorkspaceSizes {
  std::uint64_t activation = 1;   // floats: the largest norm-chain input, B·max(2C·N, C·K)
  std::uint64_t weight_grad = 1;  // B · the largest C_out·C_in
  std::uint64_t embed = 1;        // B·K·N
  std::uint64_t normalizer = 1;   // 2·B·max(K, N): a pooling softmax's normalizers (hi, lo)
  std::uint64_t point_grad = 1;   // B·C·N
  std::uint64_t cluster = 1;      // B·C·K
};

// The sizes the OANet of |config| needs at batch |batch| and |points| points.
WorkspaceSizes workspace_sizes(const ModelConfig& config, std::uint32_t batch,
                               std::uint32_t points);

struct Workspace {
  Workspace(rt::Context& context, const WorkspaceSizes& sizes);
  // A B×C×L view of the start of |buffer| (checked against its size).
  static FeatureMap view(const rt::Buffer& buffer, std::uint32_t batch, std::uint32_t channels,
                         std::uint32_t length);

  rt::Buffer activated, d_activated;  // norm-chain output = conv input, and its gradient
  rt::Buffer d_weight;                // B×C_out×C_in, summed over B into the gradient arena
  rt::Buffer embed, d_embed;          // B×K×N pooling logits and their gradient
  rt::Buffer normalizer;              // B×K×2 (pool) or B×N×2 (unpool) softmax normalizers
  rt::Buffer d_hidden;                // B×C×N, PointCN's inner gradient
  rt::Buffer cluster[4];              // B×C×K, OAFilter's inner maps and gradients
  std::uint64_t bytes() const;
};

}  // namespace oanet::layers
