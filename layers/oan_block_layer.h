// One OANet stage (OANBlock) on the device, input B×C_in×N → logits B×N, built for a capacity
// (the largest B and N it will see) and recorded at the shape set last (set_shape):
//   conv1 → l1_1 (PointCN×half) = x1_1 → down1 → l2 (OAFilter×half) → up1(x1_1, ·)
//   → [x1_1, x_up] → l1_2 (PointCN(2C→C), PointCN×(half−1)) → output conv → logits.
// Keeps every module output (what the next module's backward recomputes from) and the two
// assignment matrices; recomputes every normalization and activation in backward.
#pragma once
#include <memory>
#include <vector>

#include "layers/diff_pool_layer.h"
#include "layers/diff_unpool_layer.h"
#include "layers/oafilter_layer.h"
#include "layers/pointcn_layer.h"

namespace oanet::layers {

// The gradient buffers one block's backward flows through, shared by every stage (the stages'
// backwards run one after another).
struct BlockGradients {
  BlockGradients(rt::Context& context, const ModelConfig& config, std::uint32_t batch,
                 std::uint32_t points);
  rt::Buffer points_a, points_b;      // B×2C×N
  rt::Buffer x1_1;                    // B×C×N, the sum of x1_1's three consumers' gradients
  rt::Buffer clusters_a, clusters_b;  // B×C×K
};

class OanBlockLayer {
 public:
  // |maps|: the element of its stored maps (map_element of the precision).
  OanBlockLayer(rt::Context& context, const ModelArenas& arenas, int stage, std::uint32_t batch,
                std::uint32_t points, rt::Element maps);

  // Record at (batch, points) from now on, at most the capacity it was built for: every map it
  // keeps becomes the map of that shape at the start of its buffer, its point maps' rows |pitch|
  // apart (0: packed; the cluster maps always packed).
  void set_shape(std::uint32_t batch, std::uint32_t points, std::uint32_t pitch = 0);

  void forward(const Recorder& rec, Workspace& ws, const FeatureMap& input, bool training);
  // Parameter gradients of this stage from d_logits (B×N); the input gets none (data/detached).
  void backward(const Recorder& rec, Workspace& ws, const FeatureMap& input,
                rt::BufferRange d_logits, BlockGradients& grads);

  const FeatureBuffer& logits() const { return logits_; }  // B×1×N
  // Module outputs named as the fixtures' train/activations_stage0/<module>.
  const FeatureBuffer& conv1() const { return conv1_out_; }
  const FeatureBuffer& x1_1() const { return l1_1_out_.back(); }
  const FeatureBuffer& down1() const { return down_out_; }
  const FeatureBuffer& l2() const { return l2_out_.back(); }
  const FeatureBuffer& concat() const { return concat_; }  // B×2C×N, up1 in channels [C, 2C)
  const FeatureBuffer& l1_2() const { return l1_2_out_.back(); }

 private:
  std::string name_;  // "stage<i>", for the profile's layer marks
  std::uint32_t batch_, points_, channels_, clusters_;  // the shape set last
  std::uint32_t pitch_ = 0;                             // its point maps' row pitch (0: packed)
  ConvViews conv1_, output_;
  std::vector<std::unique_ptr<PointCnLayer>> l1_1_, l1_2_;
  std::unique_ptr<DiffPoolLayer> down1_;
  std::vector<std::unique_ptr<OaFilterLayer>> l2_;
  std::unique_ptr<DiffUnpoolLayer> up1_;
  FeatureBuffer conv1_out_, down_out_, concat_, logits_;
  std::vector<FeatureBuffer> l1_1_out_, l2_out_, l1_2_out_;
};

}  // namespace oanet::layers
