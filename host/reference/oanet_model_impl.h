// The definitions of OanetModel, for each library that instantiates it on its own network:
// oanet_model.cpp (the reference) and host/cpu/fast_model.cpp.
#pragma once
#include <algorithm>

#include "base/error.h"
#include "host/geometry/episym.h"
#include "host/geometry/fundamental.h"
#include "host/geometry/geometry_loss.h"
#include "host/geometry/weights.h"
#include "host/reference/classification_loss.h"
#include "host/reference/oanet_model.h"
#include "host/reference/pointwise.h"

namespace oanet::reference {

template <class T, class Network>
OanetModel<T, Network>::OanetModel(const ModelConfig& config)
    : config_(config), tables_(build_model_tables(config)) {
  for (int stage = 0; stage < config_.stages(); ++stage)
    blocks_.push_back(OanBlock::find(tables_, config_, stage));
  parameters_.assign(tables_.parameters.total_size(), T(0));
  gradients_.assign(tables_.parameters.total_size(), T(0));
  buffers_.assign(tables_.buffers.total_size(), T(0));
}

template <class T, class Network>
void OanetModel<T, Network>::set_state(const ModelState<float>& state) {
  OANET_CHECK(state.parameters.size() == parameters_.size(), "model state has ",
              state.parameters.size(), " parameters; this configuration needs ",
              parameters_.size());
  OANET_CHECK(state.buffers.size() == buffers_.size(), "model state has ", state.buffers.size(),
              " BatchNorm buffer values; this configuration needs ", buffers_.size());
  std::copy(state.parameters.begin(), state.parameters.end(), parameters_.begin());
  std::copy(state.buffers.begin(), state.buffers.end(), buffers_.begin());
  num_batches_tracked_ = state.num_batches_tracked;
}

template <class T, class Network>
ModelState<float> OanetModel<T, Network>::state() const {
  ModelState<float> state;
  state.parameters.assign(parameters_.begin(), parameters_.end());
  state.buffers.assign(buffers_.begin(), buffers_.end());
  state.num_batches_tracked = num_batches_tracked_;
  return state;
}

// [features, residual, w] of the previous stage, or the features alone for stage 0.
template <class T, class Network>
void OanetModel<T, Network>::build_stage_input(const ModelInputs<T>& inputs, int stage) {
  const std::int64_t b = inputs.batch, n = inputs.points, c_features = 4 + inputs.side_channels;
  std::vector<T>& input = stages_[stage].input;
  if (stage == 0) {
    input = inputs.features;
    return;
  }
  const StageSaved<T, Network>& previous = stages_[stage - 1];
  std::vector<T> with_residual(b * (c_features + 1) * n);  // B×(5+s)×N
  concat_channels(with_residual.data(), inputs.features.data(), c_features,
                  previous.residual.data(), 1, b, n);
  input.resize(b * (c_features + 2) * n);
  concat_channels(input.data(), with_residual.data(), c_features + 1, previous.weights.data(), 1, b,
                  n);
}

template <class T, class Network>
void OanetModel<T, Network>::forward(const ModelInputs<T>& inputs, bool training) {
  OANET_CHECK(inputs.side_channels == config_.side_channels, "the batch has ", inputs.side_channels,
              " side channels; the model was configured with ", config_.side_channels);
  const std::int64_t b_count = inputs.batch, n = inputs.points;
  const Arenas<T> arenas{parameters_.data(), gradients_.data(), buffers_.data()};
  stages_.resize(config_.stages());
  for (int stage = 0; stage < config_.stages(); ++stage) {
    StageSaved<T, Network>& saved = stages_[stage];
    build_stage_input(inputs, stage);
    Network::forward(saved.input.data(), blocks_[stage], arenas, b_count, n, training, saved.block);
    saved.weights.resize(b_count * n);
    relu_tanh(saved.block.logits.data(), b_count * n, saved.weights.data());
    saved.solutions.resize(b_count);
    saved.e_hat.resize(b_count * 9);
    saved.residual.resize(b_count * n);
    for (std::int64_t b = 0; b < b_count; ++b) {
      const T* xs = inputs.xs.data() + b * n * 4;  // N×4
      saved.solutions[b] = weighted_eight_point(xs, saved.weights.data() + b * n, n);
      for (int k = 0; k < 9; ++k) saved.e_hat[b * 9 + k] = T(saved.solutions[b].e[k]);
      episym(xs, saved.e_hat.data() + b * 9, n, saved.residual.data() + b * n);
    }
  }
  if (training) ++num_batches_tracked_;
}

template <class T, class Network>
std::int64_t OanetModel<T, Network>::degenerate_samples() const {
  std::int64_t count = 0;
  for (const StageSaved<T, Network>& stage : stages_)
    for (const EightPointSolution& s : stage.solutions) count += s.status != EightPointStatus::kOk;
  return count;
}

template <class T, class Network>
std::vector<StageLosses> OanetModel<T, Network>::losses(const ModelInputs<T>& inputs,
                                                        std::int64_t step, const LossConfig& loss) {
  OANET_CHECK(stages_.size() == static_cast<std::size_t>(config_.stages()),
              "losses() needs a forward() first");
  const std::int64_t b_count = inputs.batch, n = inputs.points;
  const bool geometry_active = step >= loss.loss_essential_init_iter;
  std::vector<StageLosses> out;
  for (StageSaved<T, Network>& saved : stages_) {
    StageLosses l;
    saved.d_logits.resize(b_count * n);
    saved.d_e_hat.assign(b_count * 9, T(0));
    const T* logits = saved.block.logits.data();
    l.classif =
        loss.loss_classif * double(classification_loss(logits, inputs.ys.data(), b_count, n,
                                                       loss.obj_geod_th, saved.d_logits.data()));
    for (T& d : saved.d_logits) d *= T(loss.loss_classif);
    if (geometry_active) {
      l.geo =
          loss.loss_essential * double(geometry_loss(inputs.virt.data(), saved.e_hat.data(),
                                                     b_count, std::int64_t{kVirtualPoints},
                                                     loss.geo_loss_margin, saved.d_e_hat.data()));
      for (T& d : saved.d_e_hat) d *= T(loss.loss_essential);
    }
    // The geometry loss sees the raw output (an F in fundamental mode); the L2 its E (§3.4).
    const std::vector<T> e_estimate =
        essential_estimates(saved.e_hat.data(), b_count, inputs.frames);
    l.l2 = double(essential_l2_loss(e_estimate.data(), inputs.e_gt.data(), b_count));
    const PrecisionRecall pr =
        precision_recall(logits, inputs.ys.data(), b_count, n, loss.obj_geod_th);
    l.precision = pr.precision;
    l.recall = pr.recall;
    l.loss = l.classif + l.geo;
    out.push_back(l);
  }
  return out;
}

template <class T, class Network>
void OanetModel<T, Network>::backward(const ModelInputs<T>& inputs) {
  const std::int64_t b_count = inputs.batch, n = inputs.points;
  std::fill(gradients_.begin(), gradients_.end(), T(0));
  const Arenas<T> arenas{parameters_.data(), gradients_.data(), buffers_.data()};
  std::vector<T> d_w(b_count * n), d_logits(b_count * n);  // B×N each
  for (int stage = 0; stage < config_.stages(); ++stage) {
    const StageSaved<T, Network>& saved = stages_[stage];
    OANET_CHECK(saved.d_logits.size() == static_cast<std::size_t>(b_count * n),
                "backward() needs losses() of the same forward first");
    for (std::int64_t b = 0; b < b_count; ++b)
      weighted_eight_point_backward(inputs.xs.data() + b * n * 4, saved.solutions[b],
                                    saved.d_e_hat.data() + b * 9, n, d_w.data() + b * n);
    relu_tanh_backward(saved.block.logits.data(), d_w.data(), b_count * n, d_logits.data());
    add_inplace(d_logits.data(), saved.d_logits.data(), b_count * n);
    Network::template backward<T>(nullptr, d_logits.data(), saved.input.data(), blocks_[stage],
                                  arenas, b_count, n, saved.block);
  }
}

}  // namespace oanet::reference
