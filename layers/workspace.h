// Scratch buffers shared by every layer of a network for one (B, N): what a layer needs only while
// its own kernels run (the activated conv input, recomputed in backward; per-sample weight
// gradients before their batch sum; the pooling embeddings; inner gradients). Sharing them bounds
// the memory of a training step to the stored activations plus one set of scratch; the graph's
// hazard tracking orders the reuse.
#pragma once
#include <cstdint>

#include "host/core/config.h"
#include "layers/feature_map.h"
#include "layers/precision.h"

namespace oanet::layers {

struct WorkspaceSizes {
  std::uint64_t activation = 1;   // floats: the largest norm-chain input, B·max(2C·N, C·K)
  std::uint64_t activated = 1;    // the same, or 1 in fast mode (whose convs apply the chain)
  std::uint64_t weight_grad = 1;  // B · the largest C_out·C_in
  std::uint64_t embed = 1;        // B·K·N
  std::uint64_t normalizer = 1;   // 2·B·max(K, N): a pooling softmax's normalizers (hi, lo)
  std::uint64_t point_grad = 1;   // B·C·N
  std::uint64_t cluster = 1;      // B·C·K
};

// The sizes the OANet of |config| needs at batch |batch| and |points| points in |precision|.
WorkspaceSizes workspace_sizes(const ModelConfig& config, std::uint32_t batch, std::uint32_t points,
                               Precision precision);

struct Workspace {
  // |maps|: the element of the network's stored maps (float16 in half mode), which the forward's
  // mixed map t2 takes.
  Workspace(rt::Context& context, const WorkspaceSizes& sizes,
            rt::Element maps = rt::Element::kFloat32);
  // A B×C×L view of the start of |buffer|, rows |pitch| apart (0: packed), checked against its
  // size.
  static FeatureMap view(const rt::Buffer& buffer, std::uint32_t batch, std::uint32_t channels,
                         std::uint32_t length, rt::Element element = rt::Element::kFloat32,
                         std::uint32_t pitch = 0);

  // The norm-chain output = conv input (exact mode only), and its gradient.
  rt::Buffer activated, d_activated;
  rt::Buffer d_weight;                // B×C_out×C_in, summed over B into the gradient arena
  rt::Buffer normalizer;              // B×K×2 (pool) or B×N×2 (unpool) softmax normalizers
  rt::Buffer d_hidden;                // B×C×N, PointCN's inner gradient

  // The pooling layers' maps, B×K×N, by role. Two buffers serve forward (the logits z, overwritten
  // by the hi half of exp(z − max), and that exponential's lo half) and then backward (dS and the
  // logits' gradient dz): the roles of one buffer never overlap in time. The forward's rows are
  // |pitch| apart, as the points' maps they come from (0: packed).
  FeatureMap pool_logits(std::uint32_t b, std::uint32_t k, std::uint32_t n,
                         std::uint32_t pitch = 0) const;
  FeatureMap pool_exp_lo(std::uint32_t b, std::uint32_t k, std::uint32_t n,
                         std::uint32_t pitch = 0) const;
  FeatureMap pool_d_assignment(std::uint32_t b, std::uint32_t k, std::uint32_t n) const;
  FeatureMap pool_d_logits(std::uint32_t b, std::uint32_t k, std::uint32_t n) const;
  // OAFilter's maps, B×C×K or B×K×C, by role: forward the mixed map t2 = t + unit2(t) (B×K×C);
  // backward the gradients of v (B×C×K), t2 and t (B×K×C) and h (B×C×K).
  FeatureMap oafilter_t2(std::uint32_t b, std::uint32_t c, std::uint32_t k) const;
  FeatureMap oafilter_d_v(std::uint32_t b, std::uint32_t c, std::uint32_t k) const;
  FeatureMap oafilter_d_t2(std::uint32_t b, std::uint32_t c, std::uint32_t k) const;
  FeatureMap oafilter_d_t(std::uint32_t b, std::uint32_t c, std::uint32_t k) const;
  FeatureMap oafilter_d_h(std::uint32_t b, std::uint32_t c, std::uint32_t k) const;

  std::uint64_t bytes() const;

 private:
  rt::Buffer pool_first_, pool_second_;           // pool_logits / pool_d_logits, pool_exp_lo / dS
  rt::Buffer oafilter_first_, oafilter_maps_[3];  // t2 / d_v, then d_t2, d_t, d_h
  rt::Element maps_;
};

}  // namespace oanet::layers
