#include "layers/oan_block_layer.h"

#include "base/error.h"
#include "layers/conv_ops.h"
#include "layers/pointwise_ops.h"

namespace oanet::layers {

BlockGradients::BlockGradients(rt::Context& context, const ModelConfig& config, std::uint32_t batch,
                               std::uint32_t points) {
  const std::uint64_t c = config.net_channels, k = config.clusters;
  points_a = allocate_floats(context, batch * 2 * c * points);
  points_b = allocate_floats(context, batch * 2 * c * points);
  x1_1 = allocate_floats(context, batch * c * points);
  clusters_a = allocate_floats(context, batch * c * k);
  clusters_b = allocate_floats(context, batch * c * k);
}

OanBlockLayer::OanBlockLayer(rt::Context& context, const ModelArenas& arenas, int stage,
                             std::uint32_t batch, std::uint32_t points, rt::Element maps)
    : name_("stage" + std::to_string(stage)),
      batch_(batch),
      points_(points),
      channels_(static_cast<std::uint32_t>(arenas.config().net_channels)),
      clusters_(static_cast<std::uint32_t>(arenas.config().clusters)) {
  const std::string p = arenas.config().stage_prefix(stage) + ".";
  const int half = arenas.config().blocks_per_part();
  conv1_ = arenas.conv(p + "conv1");
  output_ = arenas.conv(p + "output");
  conv1_out_ = allocate_feature(context, batch, channels_, points, maps);
  for (int i = 0; i < half; ++i) {
    l1_1_.push_back(std::make_unique<PointCnLayer>(context, arenas, p + "l1_1." + std::to_string(i),
                                                   batch, points, maps));
    l1_1_out_.push_back(allocate_feature(context, batch, channels_, points, maps));
    l2_.push_back(std::make_unique<OaFilterLayer>(context, arenas, p + "l2." + std::to_string(i),
                                                  batch, maps));
    l2_out_.push_back(allocate_feature(context, batch, channels_, clusters_, maps));
    l1_2_.push_back(std::make_unique<PointCnLayer>(context, arenas, p + "l1_2." + std::to_string(i),
                                                   batch, points, maps));
    l1_2_out_.push_back(allocate_feature(context, batch, channels_, points, maps));
  }
  down1_ = std::make_unique<DiffPoolLayer>(context, arenas, p + "down1", batch, points);
  down_out_ = allocate_feature(context, batch, channels_, clusters_, maps);
  up1_ = std::make_unique<DiffUnpoolLayer>(context, arenas, p + "up1", batch, points);
  concat_ = allocate_feature(context, batch, 2 * channels_, points, maps);
  logits_ = allocate_feature(context, batch, 1, points);
}

void OanBlockLayer::set_shape(std::uint32_t batch, std::uint32_t points, std::uint32_t pitch) {
  batch_ = batch;
  points_ = points;
  pitch_ = pitch;
  for (FeatureBuffer* f : {&conv1_out_, &concat_, &logits_}) f->reshape(batch, points, pitch);
  down_out_.reshape(batch, clusters_);
  for (auto& l : l1_1_) l->set_shape(batch, points, pitch);
  for (auto& l : l1_2_) l->set_shape(batch, points, pitch);
  for (auto& l : l2_) l->set_batch(batch);
  for (std::size_t i = 0; i < l1_1_out_.size(); ++i) {
    l1_1_out_[i].reshape(batch, points, pitch);
    l2_out_[i].reshape(batch, clusters_);
    l1_2_out_[i].reshape(batch, points, pitch);
  }
  down1_->set_shape(batch, points, pitch);
  up1_->set_shape(batch, points, pitch);
}

void OanBlockLayer::forward(const Recorder& rec, Workspace& ws, const FeatureMap& input,
                            bool training) {
  const std::string f = name_ + " forward ";
  rec.mark(f + "conv1");
  record_conv_forward(rec, conv1_, input, conv1_out_.map(), Store::kOverwrite);
  FeatureMap x = conv1_out_.map();
  for (std::size_t i = 0; i < l1_1_.size(); ++i) {
    rec.mark(f + "l1_1." + std::to_string(i));
    l1_1_[i]->forward(rec, ws, x, training, l1_1_out_[i].map());
    x = l1_1_out_[i].map();
  }
  const FeatureMap x1_1 = x;
  rec.mark(f + "down1");
  down1_->forward(rec, ws, x1_1, training, down_out_.map());
  FeatureMap y = down_out_.map();
  for (std::size_t i = 0; i < l2_.size(); ++i) {
    rec.mark(f + "l2." + std::to_string(i));
    l2_[i]->forward(rec, ws, y, training, l2_out_[i].map());
    y = l2_out_[i].map();
  }
  rec.mark(f + "up1");
  record_channel_copy(rec, x1_1, 0, concat_.map(), 0, channels_, Store::kOverwrite);
  up1_->forward(rec, ws, x1_1, y, training, concat_.map(), channels_);
  x = concat_.map();
  for (std::size_t i = 0; i < l1_2_.size(); ++i) {
    rec.mark(f + "l1_2." + std::to_string(i));
    l1_2_[i]->forward(rec, ws, x, training, l1_2_out_[i].map());
    x = l1_2_out_[i].map();
  }
  rec.mark(f + "output");
  record_conv_forward(rec, output_, x, logits_.map(), Store::kOverwrite);
}

void OanBlockLayer::backward(const Recorder& rec, Workspace& ws, const FeatureMap& input,
                             rt::BufferRange d_logits, BlockGradients& grads) {
  OANET_CHECK(pitch_ == 0 || pitch_ == points_,
              "an OANet block's backward is recorded over packed maps (a training step's)");
  const std::uint32_t b = batch_, n = points_, c = channels_, k = clusters_;
  auto points_view = [&](const rt::Buffer& buf, std::uint32_t channels) {
    return Workspace::view(buf, b, channels, n);
  };
  const FeatureMap d_logits_map{d_logits, b, 1, n};
  // Output conv and l1_2, ping-ponging between the two point gradient buffers.
  const rt::Buffer* cur = &grads.points_a;
  const rt::Buffer* other = &grads.points_b;
  const std::string bw = name_ + " backward ";
  FeatureMap d = points_view(*cur, c);
  rec.mark(bw + "output");
  record_conv_backward(rec, output_, l1_2_out_.back().map(), d_logits_map, &d, Store::kOverwrite,
                       ws);
  for (std::size_t i = l1_2_.size(); i-- > 0;) {
    const FeatureMap in = i == 0 ? concat_.map() : l1_2_out_[i - 1].map();
    const FeatureMap dx = points_view(*other, in.channels);
    rec.mark(bw + "l1_2." + std::to_string(i));
    l1_2_[i]->backward(rec, ws, in, d, dx);
    std::swap(cur, other);
    d = dx;
  }
  // d is the concatenation's gradient (B×2C×N): x1_1 directly, and through up1.
  const FeatureMap d_x1_1 = points_view(grads.x1_1, c);
  rec.mark(bw + "up1");
  record_channel_copy(rec, d, 0, d_x1_1, 0, c, Store::kOverwrite);
  FeatureMap dk = Workspace::view(grads.clusters_a, b, c, k);
  FeatureMap dk_other = Workspace::view(grads.clusters_b, b, c, k);
  up1_->backward(rec, ws, l1_1_out_.back().map(), l2_out_.back().map(), d, c, d_x1_1, dk);
  for (std::size_t i = l2_.size(); i-- > 0;) {
    const FeatureMap in = i == 0 ? down_out_.map() : l2_out_[i - 1].map();
    rec.mark(bw + "l2." + std::to_string(i));
    l2_[i]->backward(rec, ws, in, dk, dk_other);
    std::swap(dk, dk_other);
  }
  rec.mark(bw + "down1");
  down1_->backward(rec, ws, l1_1_out_.back().map(), dk, d_x1_1, Store::kAdd);
  // l1_1, then conv1 (parameter gradients only).
  d = d_x1_1;
  for (std::size_t i = l1_1_.size(); i-- > 0;) {
    const FeatureMap in = i == 0 ? conv1_out_.map() : l1_1_out_[i - 1].map();
    const FeatureMap dx = points_view(*other, c);
    rec.mark(bw + "l1_1." + std::to_string(i));
    l1_1_[i]->backward(rec, ws, in, d, dx);
    std::swap(cur, other);
    d = dx;
  }
  rec.mark(bw + "conv1");
  record_conv_backward(rec, conv1_, input, d, nullptr, Store::kOverwrite, ws);
}

}  // namespace oanet::layers
