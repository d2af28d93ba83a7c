#include "host/reference/flop_count.h"

namespace oanet::reference {
namespace {

constexpr double kNormForward = 5, kNormBackward = 8;        // per value: statistics, normalize
constexpr double kSoftmaxForward = 4, kSoftmaxBackward = 3;  // per value

class FlopCounter {
 public:
  explicit FlopCounter(double batch) : b_(batch) {}
  const ModelFlops& flops() const { return flops_; }

  // 1×1 conv C_in → C_out over P points; |input_gradient|: whether the backward needs d_in.
  void conv(double c_in, double c_out, double p, bool input_gradient = true) {
    const double product = 2 * b_ * c_in * c_out * p;
    flops_.forward += product + b_ * c_out * p;                       // + bias
    flops_.backward += product + b_ * c_out * p;                      // d_weight, d_bias
    if (input_gradient) flops_.backward += product;                   // d_in
  }
  // [InstanceNorm →] BatchNorm → ReLU → conv.
  void norm_act_conv(double c_in, double c_out, double p, bool instance_norm) {
    const double values = b_ * c_in * p;
    const double norms = instance_norm ? 2 : 1;
    flops_.forward += values * (norms * kNormForward + 2 + 1);   // + affine, ReLU
    flops_.backward += values * (norms * kNormBackward + 1);
    conv(c_in, c_out, p);
  }
  void add(double values) {
    flops_.forward += values;
    flops_.backward += values;
  }
  void pointcn(double c_in, double c_out, double n) {
    norm_act_conv(c_in, c_out, n, true);
    norm_act_conv(c_out, c_out, n, true);
    if (c_in != c_out) conv(c_in, c_out, n);
    add(b_ * c_out * n);
  }
  // diff_pool and diff_unpool: the embedding, its softmax and the C×K×N products (one forward,
  // two backward).
  void pool(double c, double k, double n) {
    norm_act_conv(c, k, n, true);
    flops_.forward += b_ * k * n * kSoftmaxForward + 2 * b_ * c * k * n;
    flops_.backward += b_ * k * n * kSoftmaxBackward + 4 * b_ * c * k * n;
    add(b_ * c * n);  // the two paths into d_in
  }
  void oafilter(double c, double k) {
    norm_act_conv(c, c, k, true);
    norm_act_conv(k, k, c, false);
    add(b_ * c * k);
    norm_act_conv(c, c, k, true);
    add(b_ * c * k);
  }
  void eight_point(double n) {
    flops_.forward += b_ * n * (2 * 81 + 2);   // Gram, relu(tanh)
    flops_.backward += b_ * n * (2 * 81 + 3);  // X_i d_gram X_iᵀ, relu(tanh) backward
  }

 private:
  double b_;
  ModelFlops flops_;
};

}  // namespace

ModelFlops count_model_flops(const ModelConfig& config, std::int64_t batch, std::int64_t points) {
  FlopCounter f(static_cast<double>(batch));
  const double c = config.net_channels, k = config.clusters, n = static_cast<double>(points);
  const int half = config.blocks_per_part();
  for (int stage = 0; stage < config.stages(); ++stage) {
    f.conv(config.stage_input_channels(stage), c, n, false);
    for (int i = 0; i < half; ++i) f.pointcn(c, c, n);
    f.pool(c, k, n);
    for (int i = 0; i < half; ++i) f.oafilter(c, k);
    f.pool(c, k, n);
    for (int i = 0; i < half; ++i) f.pointcn(i == 0 ? 2 * c : c, c, n);
    f.conv(c, 1, n);
    f.eight_point(n);
  }
  return f.flops();
}

}  // namespace oanet::reference
