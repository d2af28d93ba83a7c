#include "layers/vulkan_network.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"
#include "host/core/float16.h"
#include "host/geometry/fundamental.h"
#include "host/geometry/geometry_loss.h"
#include "layers/eight_point_ops.h"
#include "layers/optimizer_ops.h"
#include "layers/pointwise_ops.h"
#include "layers/rank_sync_ops.h"

namespace oanet::layers {

struct VulkanNetwork::Stage {
  std::unique_ptr<OanBlockLayer> block;
  FeatureBuffer input;    // B×C_in×N
  rt::Buffer weights;     // B×N, relu(tanh(logits))
  rt::Buffer gram;        // B×kGramValues float, HostShared
  rt::Buffer e;           // B×9 float, HostShared
  rt::Buffer residual;    // B×N, episym under e (the next stage's input)
  rt::Buffer d_gram;      // B×18 float, HostShared: dL/dXwX = sym(u eᵀ) as (u, e)
  rt::Buffer d_logits;    // B×N
  rt::Buffer cls_stats;   // B×8, HostShared
  rt::Buffer logits_host; // B×N, HostShared copy of the block's logits (read without staging)
  std::vector<EightPointSolution> solutions;  // B
};

VulkanNetwork::VulkanNetwork(rt::Context& context, ModelArenas& arenas,
                             const KernelTuning& tuning, std::uint32_t batch,
                             std::uint32_t points, NetworkOptions options)
    : context_(context),
      arenas_(arenas),
      tuning_(tuning),
      batch_capacity_(batch),
      points_capacity_(points),
      batch_(batch),
      points_(points),
      options_(options) {
  const std::uint64_t before = context.memory_stats().allocated_bytes;
  const ModelConfig& config = arenas.config();
  OANET_CHECK(batch > 0 && points > 0, "a Vulkan network needs at least one pair and one point");
  placeholder_ = allocate_floats(context, 4);
  const rt::Element maps = map_element(options.precision);
  // Every per-point buffer holds the capacity's padded rows (network_footprint counts the same).
  const std::uint32_t slots = quad_pitch(points);
  workspace_ = std::make_unique<Workspace>(
      context, workspace_sizes(config, batch, slots, options.precision), maps);
  gradients_ = std::make_unique<BlockGradients>(context, config, batch, slots);
  const std::uint64_t bn = std::uint64_t(batch) * slots;
  xs_ = allocate_floats(context, bn * 4);
  ys_ = allocate_floats(context, bn);
  sides_ = allocate_floats(context, std::max<std::uint64_t>(bn * config.side_channels, 1));
  const std::uint64_t gram_bytes = std::uint64_t(batch) * kGramValues * 4;
  for (int s = 0; s < config.stages(); ++s) {
    auto st = std::make_unique<Stage>();
    st->block = std::make_unique<OanBlockLayer>(context, arenas, s, batch, slots, maps);
    st->input = allocate_feature(context, batch,
                                 static_cast<std::uint32_t>(config.stage_input_channels(s)), slots);
    st->weights = allocate_floats(context, bn);
    st->gram = context.allocate(gram_bytes, rt::BufferUsage::HostShared);
    st->e = allocate_floats(context, std::uint64_t(batch) * 9, rt::BufferUsage::HostShared);
    st->residual = allocate_floats(context, bn);
    st->d_gram = allocate_floats(context, std::uint64_t(batch) * 18, rt::BufferUsage::HostShared);
    st->d_logits = allocate_floats(context, bn);
    st->cls_stats = allocate_floats(context, std::uint64_t(batch) * 8, rt::BufferUsage::HostShared);
    st->logits_host = allocate_floats(context, bn, rt::BufferUsage::HostShared);
    st->solutions.resize(batch);
    stages_.push_back(std::move(st));
  }
  nan_flag_ = context.allocate(sizeof(std::uint32_t), rt::BufferUsage::HostShared);
  adam_hyper_ = allocate_floats(context, 8, rt::BufferUsage::HostShared);
  if (options_.ranks && options_.ranks->size() > 1) {
    // The widest normalized tensor: a concatenation of two C-channel maps, the K clusters of an
    // OAFilter, or the last stage's input.
    const int widest_norm = std::max({2 * config.net_channels, config.clusters,
                                      config.stage_input_channels(config.stages() - 1)});
    rank_staging_ = allocate_floats(
        context,
        rank_staging_floats(arenas.parameter_floats(), static_cast<std::uint32_t>(widest_norm)),
        rt::BufferUsage::HostShared);
  }
  device_bytes_ = context.memory_stats().allocated_bytes - before;
  lay_out(points);
  ran_pitch_ = points;
  current_ = &graphs_.at(batch, points);
}

VulkanNetwork::~VulkanNetwork() = default;

void VulkanNetwork::use_shape(std::uint32_t batch, std::uint32_t points) {
  OANET_CHECK(batch > 0 && points > 0 && batch <= batch_capacity_ && points <= points_capacity_,
              "a ", batch, "×", points, " batch given to the Vulkan network built for up to ",
              batch_capacity_, "×", points_capacity_,
              " (VulkanBackend::network builds a larger one)");
  if (batch == batch_ && points == points_) return;
  batch_ = batch;
  points_ = points;
  for (auto& st : stages_) st->solutions.resize(batch);
  current_ = &graphs_.at(batch, points);
}

std::uint32_t VulkanNetwork::forward_pitch() const {
  return options_.pad_rows ? quad_pitch(points_) : points_;
}

void VulkanNetwork::lay_out(std::uint32_t pitch) {
  if (laid_out_ == Layout{batch_, points_, pitch}) return;
  laid_out_ = {batch_, points_, pitch};
  for (auto& st : stages_) {
    st->input.reshape(batch_, points_, pitch);
    st->block->set_shape(batch_, points_, pitch);
  }
}

rt::BufferRange VulkanNetwork::packed(const rt::Buffer& buffer, std::uint64_t per_sample) const {
  return rt::float_range(buffer, 0, std::uint64_t(batch_) * per_sample);
}

RankSync VulkanNetwork::rank_sync() const {
  return {options_.ranks, rank_staging_.size_bytes() ? &rank_staging_ : nullptr};
}

std::unique_ptr<rt::Graph> VulkanNetwork::new_graph() {
  rt::GraphOptions o;
  o.profile = options_.profile;
  return std::make_unique<rt::Graph>(context_, o);
}

void VulkanNetwork::upload_inputs(const Batch& batch) {
  const std::uint64_t bn = std::uint64_t(batch_) * points_;
  const int s = arenas_.config().side_channels;
  OANET_CHECK(batch.side_channels == s, "the batch has ", batch.side_channels,
              " side channels; the model was configured with ", s);
  OANET_CHECK(batch.xs.size() == bn * 4, "batch xs has ", batch.xs.size(), " values, expected B×N×4 = ",
              bn * 4);
  OANET_CHECK(batch.ys.size() == bn, "batch ys has ", batch.ys.size(), " values, expected B×N = ", bn);
  context_.upload(xs_, batch.xs);
  context_.upload(ys_, batch.ys);
  if (s > 0) {
    OANET_CHECK(batch.sides.size() == bn * s, "batch sides has ", batch.sides.size(),
                " values, expected B×N×s = ", bn * s);
    context_.upload(sides_, batch.sides);
  }
}

void VulkanNetwork::record_forward(const Recorder& rec, bool training, LastSolve last_solve) {
  const int stages = static_cast<int>(stages_.size());
  const std::uint32_t pitch = laid_out_.pitch;
  const std::uint64_t n = points_;
  const std::uint32_t side_channels = static_cast<std::uint32_t>(arenas_.config().side_channels);
  const rt::BufferRange xs = packed(xs_, n * 4);
  const rt::BufferRange sides = side_channels > 0 ? packed(sides_, n * side_channels)
                                                  : rt::whole(sides_);  // 1 unread float
  for (int s = 0; s < stages; ++s) {
    Stage& st = *stages_[s];
    const Stage* prev = s > 0 ? stages_[s - 1].get() : nullptr;
    // The per-point vectors (logits, weights, residual) have samples |pitch| apart, as the maps.
    const rt::BufferRange weights = packed(st.weights, pitch), gram = packed(st.gram, kGramValues),
                          e = packed(st.e, 9);
    rec.mark("stage" + std::to_string(s) + " input");
    record_stage_input(rec, xs, sides, side_channels,
                       prev ? packed(prev->residual, pitch) : rt::whole(placeholder_),
                       prev ? packed(prev->weights, pitch) : rt::whole(placeholder_),
                       prev != nullptr, st.input.map());
    st.block->forward(rec, *workspace_, st.input.map(), training);
    rec.mark("stage" + std::to_string(s) + " eight-point (weights, Gram, residual)");
    record_weights(rec, st.block->logits().map().range, std::uint64_t(batch_) * pitch, weights);
    record_gram(rec, xs, weights, batch_, points_, pitch, gram);
    rec.graph().copy(st.block->logits().map().range, packed(st.logits_host, pitch),
                     "logits_to_host");
    if (s + 1 < stages) {
      rec.host_step([this, s] { solve_stage(s); }, {rt::reads(gram), rt::writes(e)},
                    "eight_point_solve");
      record_episym(rec, xs, e, batch_, points_, pitch, packed(st.residual, pitch));
    } else if (last_solve == LastSolve::kWithLosses) {
      std::vector<rt::Binding> access{rt::reads(gram), rt::writes(e)};
      for (const auto& other : stages_) access.push_back(rt::writes(packed(other->d_gram, 18)));
      rec.host_step(
          [this, s] {
            solve_stage(s);
            host_losses_backward();
          },
          std::move(access), "eight_point_solve_and_backward");
    }
  }
}

void VulkanNetwork::record_train_tail(const Recorder& rec, const LossConfig& loss) {
  const float geod_th = static_cast<float>(loss.obj_geod_th);
  const rt::BufferRange xs = packed(xs_, std::uint64_t(points_) * 4), ys = packed(ys_, points_);
  for (auto& st : stages_) {
    const rt::BufferRange logits = st->block->logits().map().range;
    const rt::BufferRange cls_stats = packed(st->cls_stats, 8);
    const rt::BufferRange d_logits = packed(st->d_logits, points_);
    rec.mark("losses and eight-point backward");
    record_classification_loss(rec, logits, ys, batch_, points_, geod_th, cls_stats);
    record_gram_backward(rec, xs, logits, packed(st->d_gram, 18), batch_, points_, d_logits);
    record_classification_loss_backward(rec, logits, ys, cls_stats, batch_, points_, geod_th,
                                        static_cast<float>(loss.loss_classif), d_logits);
    st->block->backward(rec, *workspace_, st->input.map(), d_logits, *gradients_);
  }
  const std::uint64_t n = arenas_.parameter_floats();
  if (rec.synced()) {
    rec.mark("gradient mean over ranks");
    record_mean_over_ranks(rec, {rt::float_range(arenas_.gradients(), 0, n)}, "gradients");
  }
  rec.mark("NaN guard and Adam");
  record_finite_check(rec, rt::whole(arenas_.gradients()), n, rt::whole(nan_flag_));
  record_adam(rec, rt::whole(arenas_.parameters()), rt::whole(arenas_.gradients()),
              rt::whole(arenas_.adam_m()), rt::whole(arenas_.adam_v()), rt::whole(adam_hyper_),
              rt::whole(nan_flag_), n);
}

void VulkanNetwork::solve_stage(int stage) {
  Stage& st = *stages_[stage];
  float* e = static_cast<float*>(st.e.mapped());
  for (std::uint32_t b = 0; b < batch_; ++b) {
    Matrix9d gram;
    std::int64_t nonzero = 0;
    const float* v = static_cast<const float*>(st.gram.mapped()) + kGramValues * b;
    for (int i = 0; i < 81; ++i) gram(i / 9, i % 9) = double(v[i]) + double(v[81 + i]);
    nonzero = static_cast<std::int64_t>(v[162]);
    st.solutions[b] = eight_point_solve(gram, nonzero);
    for (int k = 0; k < 9; ++k) e[9 * b + k] = static_cast<float>(st.solutions[b].e[k]);
  }
}

void VulkanNetwork::host_losses_backward() {
  geo_loss_.assign(stages_.size(), 0.0);
  const std::vector<double> virt(virt_.begin(), virt_.end());
  for (std::size_t s = 0; s < stages_.size(); ++s) {
    Stage& st = *stages_[s];
    std::vector<double> e_hat(std::size_t(batch_) * 9), d_e(std::size_t(batch_) * 9, 0.0);
    for (std::uint32_t b = 0; b < batch_; ++b)
      for (int k = 0; k < 9; ++k) e_hat[9 * b + k] = double(float(st.solutions[b].e[k]));
    // The loss is always reported; its gradient enters only once the schedule has started.
    geo_loss_[s] = geometry_loss(virt.data(), e_hat.data(), batch_, std::int64_t{kVirtualPoints},
                                 loss_.geo_loss_margin, d_e.data());
    float* d_gram = static_cast<float*>(st.d_gram.mapped());
    for (std::uint32_t b = 0; b < batch_; ++b) {
      Vector9d g = Vector9d::Zero();
      if (geometry_active_)
        for (int k = 0; k < 9; ++k) g[k] = loss_.loss_essential * d_e[9 * b + k];
      // dL/dXwX = sym(u eᵀ) with u = 2 (dL/dXwX) e: uploaded as (u, e) (gram_backward_logits).
      const Vector9d& e = st.solutions[b].e;
      const Vector9d u = 2.0 * (eight_point_backward(st.solutions[b], g) * e);
      for (int k = 0; k < 9; ++k) {
        d_gram[18 * b + k] = static_cast<float>(u[k]);
        d_gram[18 * b + 9 + k] = static_cast<float>(e[k]);
      }
    }
  }
}

ForwardResult VulkanNetwork::collect_forward() {
  ForwardResult result;
  for (auto& st : stages_) {
    StageOutput out;
    const float* logits = static_cast<const float*>(st->logits_host.mapped());
    for (std::uint32_t b = 0; b < batch_; ++b) {
      const float* row = logits + std::size_t(b) * ran_pitch_;
      out.logits.insert(out.logits.end(), row, row + points_);
    }
    for (const EightPointSolution& sol : st->solutions) {
      for (int k = 0; k < 9; ++k) out.e_hat.push_back(sol.e[k]);
      result.degenerate_samples += sol.status != EightPointStatus::kOk;
    }
    result.stages.push_back(std::move(out));
  }
  return result;
}

void VulkanNetwork::check_finite(const std::vector<double>& logits, std::size_t stage) const {
  const auto bad =
      std::find_if(logits.begin(), logits.end(), [](double v) { return !std::isfinite(v); });
  if (bad == logits.end()) return;
  const std::size_t at = static_cast<std::size_t>(bad - logits.begin());
  const bool half = options_.precision == Precision::kHalf;
  throw Error(detail::concat(
      "stage ", stage, " logit ", at % points_, " of pair ", at / points_, " in the batch is ",
      *bad, ": ",
      half ? "a float16 map overflowed (|value| > 65504) in --precision half; run it with "
             "--precision fast"
           : "the model overflows float32 on this input (check the checkpoint and the input)"));
}

ForwardResult VulkanNetwork::forward(const Batch& batch, bool training) {
  use_shape(static_cast<std::uint32_t>(batch.batch), static_cast<std::uint32_t>(batch.points));
  upload_inputs(batch);
  std::unique_ptr<rt::Graph>& graph = training ? current_->train_forward : current_->eval;
  if (!graph) {
    lay_out(forward_pitch());
    graph = new_graph();
    const Recorder rec(*graph, tuning_, placeholder_, options_.precision, nullptr, rank_sync());
    record_forward(rec, training, LastSolve::kAfterGraph);
    ++graphs_recorded_;
  }
  graph->run();
  current_->last = graph.get();
  ran_pitch_ = forward_pitch();
  solve_stage(static_cast<int>(stages_.size()) - 1);
  ForwardResult result = collect_forward();
  for (std::size_t s = 0; s < result.stages.size(); ++s) check_finite(result.stages[s].logits, s);
  return result;
}

StepReport VulkanNetwork::train_step(const Batch& batch, std::int64_t step,
                                     const LossConfig& loss, const AdamConfig& adam,
                                     std::int64_t adam_step) {
  use_shape(static_cast<std::uint32_t>(batch.batch), static_cast<std::uint32_t>(batch.points));
  upload_inputs(batch);
  OANET_CHECK(batch.virt.size() == std::size_t(batch_) * kVirtualPoints * 4, "batch virt has ",
              batch.virt.size(), " values, expected B×400×4");
  OANET_CHECK(batch.Rs.size() == std::size_t(batch_) * 9 && batch.ts.size() == std::size_t(batch_) * 3,
              "batch Rs/ts must hold B×9 and B×3 values");
  virt_ = batch.virt;
  loss_ = loss;
  geometry_active_ = step >= loss.loss_essential_init_iter;
  const double t = double(adam_step + 1);
  float* hyper = static_cast<float*>(adam_hyper_.mapped());
  hyper[0] = static_cast<float>(adam.lr);
  hyper[1] = static_cast<float>(adam.beta1);
  hyper[2] = static_cast<float>(adam.beta2);
  hyper[3] = static_cast<float>(adam.eps);
  hyper[4] = static_cast<float>(1.0 - std::pow(adam.beta1, t));
  hyper[5] = static_cast<float>(std::sqrt(1.0 - std::pow(adam.beta2, t)));
  // Push constants bake obj_geod_th and loss_classif into the recording.
  ShapeGraphs& g = *current_;
  if (!g.train || g.train_loss.obj_geod_th != loss.obj_geod_th ||
      g.train_loss.loss_classif != loss.loss_classif) {
    lay_out(points_);  // a training step's maps are packed: its backward kernels read them so
    g.train = new_graph();
    g.train_marks = LayerMarks{};
    const Recorder rec(*g.train, tuning_, placeholder_, options_.precision, &g.train_marks,
                       rank_sync());
    record_forward(rec, true, LastSolve::kWithLosses);
    record_train_tail(rec, loss);
    g.train_loss = loss;
    ++graphs_recorded_;
  }
  g.train->run();
  g.last = g.train.get();
  ran_pitch_ = points_;

  StepReport report;
  const ForwardResult fwd = collect_forward();
  report.degenerate_samples = fwd.degenerate_samples;
  std::vector<double> e_gt(std::size_t(batch_) * 9);
  for (std::uint32_t b = 0; b < batch_; ++b) {
    const std::vector<double> R(batch.Rs.begin() + 9 * b, batch.Rs.begin() + 9 * b + 9);
    const std::vector<double> tv(batch.ts.begin() + 3 * b, batch.ts.begin() + 3 * b + 3);
    essential_from_pose(R.data(), tv.data(), e_gt.data() + 9 * b);
  }
  for (std::size_t s = 0; s < stages_.size(); ++s) {
    const float* stats = static_cast<const float*>(stages_[s]->cls_stats.mapped());
    StageLosses l;
    double cls = 0, precision = 0, recall = 0;
    for (std::uint32_t b = 0; b < batch_; ++b) {
      const float* v = stats + 8 * b;
      cls += 0.5 * v[0] / std::max(1.0, double(v[2])) + 0.5 * v[1] / std::max(1.0, double(v[3]));
      precision += v[5] > 0 ? double(v[4]) / v[5] : 0.0;
      recall += v[2] > 0 ? double(v[4]) / v[2] : 0.0;
    }
    l.classif = loss.loss_classif * cls / batch_;
    l.precision = precision / batch_;
    l.recall = recall / batch_;
    l.geo = geometry_active_ ? loss.loss_essential * geo_loss_[s] : 0.0;
    std::vector<double> e_hat(fwd.stages[s].e_hat.begin(), fwd.stages[s].e_hat.end());
    for (double& v : e_hat) v = double(float(v));
    // The geometry loss saw the raw output (an F in fundamental mode); the L2 sees its E (§3.4).
    const std::vector<double> e_estimate = essential_estimates(e_hat.data(), batch_, batch.frames);
    l.l2 = essential_l2_loss(e_estimate.data(), e_gt.data(), batch_);
    l.loss = l.classif + l.geo;
    report.loss_total += l.loss;
    report.stages.push_back(l);
  }
  report.skipped = *static_cast<const std::uint32_t*>(nan_flag_.mapped()) != 0;
  return report;
}

std::size_t VulkanNetwork::train_step_submits() const {
  return current_->train ? current_->train->segment_count() : 0;
}

std::vector<std::pair<std::string, double>> VulkanNetwork::train_step_layer_times(
    const std::vector<rt::NodeTiming>& timings) const {
  return current_->train ? current_->train_marks.sum(timings)
                         : std::vector<std::pair<std::string, double>>{};
}

std::vector<rt::NodeTiming> VulkanNetwork::last_timings() const {
  return current_->last ? current_->last->timings() : std::vector<rt::NodeTiming>{};
}

std::vector<float> VulkanNetwork::activation(int stage, const std::string& module) const {
  const OanBlockLayer& block = *stages_.at(static_cast<std::size_t>(stage))->block;
  // The current shape's map as the last run left it, its padding dropped (cluster maps are
  // packed): not the whole capacity.
  auto get = [&](const FeatureBuffer& f, bool points) {
    const std::uint32_t length = points ? points_ : f.length,
                        pitch = points ? ran_pitch_ : f.length;
    const std::size_t rows = std::size_t(batch_) * f.channels;
    std::vector<float> stored(rows * pitch);
    if (f.element == rt::Element::kFloat32) {
      context_.download(f.buffer, stored.data(), stored.size() * sizeof(float));
    } else {
      std::vector<std::uint16_t> bits(stored.size());
      context_.download(f.buffer, bits.data(), bits.size() * sizeof(std::uint16_t));
      std::transform(bits.begin(), bits.end(), stored.begin(), float16_to_float);
    }
    std::vector<float> values;
    values.reserve(rows * length);
    for (std::size_t r = 0; r < rows; ++r)
      values.insert(values.end(), stored.begin() + r * pitch, stored.begin() + r * pitch + length);
    return values;
  };
  if (module == "conv1") return get(block.conv1(), true);
  if (module == "l1_1") return get(block.x1_1(), true);
  if (module == "down1") return get(block.down1(), false);
  if (module == "l2") return get(block.l2(), false);
  if (module == "l1_2") return get(block.l1_2(), true);
  if (module == "output") return get(block.logits(), true);
  OANET_CHECK(module == "up1", "no module named '", module,
              "' (conv1, l1_1, down1, l2, up1, l1_2, output)");
  const std::vector<float> concat = get(block.concat(), true);
  const std::size_t half = concat.size() / (2 * batch_);
  std::vector<float> up;
  for (std::uint32_t b = 0; b < batch_; ++b)
    up.insert(up.end(), concat.begin() + (2 * b + 1) * half, concat.begin() + (2 * b + 2) * half);
  return up;
}

}  // namespace oanet::layers
