// The whole OANet on the CPU, templated on the scalar type: forward (eval or train) through every
// stage, the losses of every stage, and the backward to every parameter.
//
//   stage 0 input:  features = [x1, y1, x2, y2, sides]                     B×(4+s)×N
//   stage i input:  [features, residual_{i−1}, w_{i−1}] (both detached)     B×(6+s)×N
//   each stage:     logits = OANBlock(input)                                B×N
//                   w = relu(tanh(logits)), e_hat = weighted eight-point(xs, w) per sample   B×9
//                   residual = episym(xs, e_hat)                            B×N
//   per stage loss: loss_classif·L_cls(logits) + [step ≥ init_iter]·loss_essential·L_geo(e_hat)
//   loss_total = Σ stages.
// Gradients reach a stage's parameters only from its own loss (the passed tensors are detached),
// through the logits directly and through e_hat → XwX → w → logits.
//
// Usage: set_state(...); forward(inputs, training); then for training losses(...) and
// backward(inputs): gradients() holds d loss_total / d parameters (overwritten by each backward).
//
// |Network| computes each stage's OANBlock: ReferenceNetwork (this folder's layers) by default;
// the fast CPU network (host/cpu/fast_network.h) shares everything around the blocks. A Network
// has Saved<T> (with a `logits` member, B×N), forward and backward with the signatures of
// oan_block_forward / oan_block_backward, and kName, the backend's name.
#pragma once
#include <vector>

#include "host/core/config.h"
#include "host/core/model_api.h"
#include "host/core/parameters.h"
#include "host/geometry/eight_point.h"
#include "host/reference/model_inputs.h"
#include "host/reference/oan_block.h"

namespace oanet::reference {

// The reference's OANBlock (oan_block.h).
struct ReferenceNetwork {
  template <class T>
  using Saved = OanBlockSaved<T>;
  static constexpr const char* kName = "cpu";
  template <class T>
  static void forward(const T* in, const OanBlock& block, const Arenas<T>& arenas,
                      std::int64_t batch, std::int64_t points, bool training, Saved<T>& saved) {
    oan_block_forward(in, block, arenas, batch, points, training, saved);
  }
  template <class T>
  static void backward(T* d_in, const T* d_logits, const T* in, const OanBlock& block,
                       const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                       const Saved<T>& saved) {
    oan_block_backward(d_in, d_logits, in, block, arenas, batch, points, saved);
  }
};

// What one stage's forward produced and what its backward reads.
template <class T, class Network = ReferenceNetwork>
struct StageSaved {
  std::vector<T> input;                       // B×C_in×N, the stage input
  typename Network::template Saved<T> block;  // module outputs; block.logits is B×N
  std::vector<T> weights;                     // B×N, relu(tanh(logits))
  std::vector<EightPointSolution> solutions;  // B
  std::vector<T> e_hat;                       // B×9, row-major, unit norm
  std::vector<T> residual;                    // B×N, episym(xs, e_hat): the next stage's input
  std::vector<T> d_logits;                    // B×N, d loss_total / d logits (set by losses)
  std::vector<T> d_e_hat;                     // B×9, d loss_total / d e_hat (set by losses)
};

template <class T, class Network = ReferenceNetwork>
class OanetModel {
 public:
  explicit OanetModel(const ModelConfig& config);

  const ModelConfig& config() const { return config_; }
  const ModelTables& tables() const { return tables_; }
  // Flat arenas in the layout of tables(): parameters, d loss / d parameters, running statistics.
  std::vector<T>& parameters() { return parameters_; }
  const std::vector<T>& parameters() const { return parameters_; }
  const std::vector<T>& gradients() const { return gradients_; }
  std::vector<T>& buffers() { return buffers_; }
  const std::vector<T>& buffers() const { return buffers_; }
  std::int64_t num_batches_tracked() const { return num_batches_tracked_; }

  // From/to the float32 state every backend shares (throws naming the arena whose size differs).
  void set_state(const ModelState<float>& state);
  ModelState<float> state() const;

  // Every stage; training mode uses batch statistics and updates the running ones.
  void forward(const ModelInputs<T>& inputs, bool training);
  const std::vector<StageSaved<T, Network>>& stages() const { return stages_; }
  // Samples of the last forward whose eight-point problem was degenerate, over all stages.
  std::int64_t degenerate_samples() const;

  // Losses of every stage of the last forward; also sets each stage's d_logits and d_e_hat.
  std::vector<StageLosses> losses(const ModelInputs<T>& inputs, std::int64_t step,
                                  const LossConfig& loss);
  // d loss_total / d parameters into gradients() (overwritten), from the last losses().
  void backward(const ModelInputs<T>& inputs);

 private:
  void build_stage_input(const ModelInputs<T>& inputs, int stage);

  ModelConfig config_;
  ModelTables tables_;
  std::vector<OanBlock> blocks_;  // one per stage
  std::vector<T> parameters_, gradients_, buffers_;
  std::int64_t num_batches_tracked_ = 0;
  std::vector<StageSaved<T, Network>> stages_;
};

}  // namespace oanet::reference
