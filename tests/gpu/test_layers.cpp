// Every layer of the network on the GPU (layers/*_layer) against the CPU reference's layer of the
// same name in double precision, forward in eval and training mode (output and running
// statistics) and backward in training mode (input gradient and every parameter gradient of the
// layer), on small odd shapes: C = 12, K = 7 clusters (not a power of two), N = 37 and 70 points
// (not multiples of any workgroup size), B = 1 and 2.
//
// Tolerances (relative, max|gpu − ref| / max|ref|): forward 1e-4 — float32 matmuls and two-pass
// statistics err by ~1e-6 per layer, amplified by the normalizations of a unit chain by ≲ 10²;
// gradients 1e-3 — backward goes through twice the number of normalizations (three mean
// subtractions each). A gradient whose exact value is ~0 (a conv bias feeding an InstanceNorm) is
// measured against 1e-3 of the layer's largest gradient, as the parity fixtures do.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "host/reference/diff_pool.h"
#include "host/reference/diff_unpool.h"
#include "host/reference/oafilter.h"
#include "host/reference/pointcn.h"
#include "layers/diff_pool_layer.h"
#include "layers/diff_unpool_layer.h"
#include "layers/oafilter_layer.h"
#include "layers/pointcn_layer.h"
#include "tests/gpu/gpu_test_support.h"
#include "tests/gpu/random_model.h"

namespace oanet::test {
namespace {

constexpr double kForwardTolerance = 1e-4;
constexpr double kGradientTolerance = 1e-3;

struct LayerShape {
  std::uint32_t batch, points;
};

ModelConfig small_config() {
  ModelConfig c;
  c.net_channels = 12;
  c.clusters = 7;
  c.net_depth = 4;  // two stages of depth 2: one block per part
  c.iter_num = 1;
  return c;
}

class LayerTest : public GpuLayerTest, public ::testing::WithParamInterface<LayerShape> {
 protected:
  void SetUp() override {
    GpuLayerTest::SetUp();
    reset_state();
  }
  // Fresh arenas and reference state (each case of a test starts from the drawn model).
  void reset_state() {
    ws_.reset();
    arenas_.reset();
    model_ = random_model(small_config(), 5);
    arenas_ = std::make_unique<layers::ModelArenas>(ctx(), model_.config);
    arenas_->upload_parameters(model_.parameters_f());
    arenas_->upload_running(model_.buffers_f());
    shape_ = GetParam();
    ws_ = std::make_unique<layers::Workspace>(
        ctx(), layers::workspace_sizes(model_.config, shape_.batch, shape_.points));
    ref_gradients_.assign(model_.parameters.size(), 0.0);
    ref_buffers_ = model_.buffers;
  }
  void TearDown() override {
    ws_.reset();
    arenas_.reset();
    GpuLayerTest::TearDown();
  }

  reference::Arenas<double> ref_arenas() {
    return {model_.parameters.data(), ref_gradients_.data(), ref_buffers_.data()};
  }

  // Every parameter gradient and running statistic whose name starts with |prefix|.
  void expect_tensors_match(const std::string& prefix) {
    const auto grads = arenas_->download_gradients();
    double largest = 0;
    for (double g : ref_gradients_) largest = std::max(largest, std::abs(g));
    for (const TensorSpec& s : model_.tables.parameters.specs()) {
      if (s.name.rfind(prefix, 0) != 0) continue;
      const std::vector<double> gpu(grads.begin() + s.offset, grads.begin() + s.offset + s.size);
      const std::vector<double> ref(ref_gradients_.begin() + s.offset,
                                    ref_gradients_.begin() + s.offset + s.size);
      EXPECT_LE(relative_error(gpu, ref, 1e-3 * largest), kGradientTolerance) << s.name;
    }
  }
  void expect_running_match(const std::string& prefix) {
    const auto running = arenas_->download_running();
    for (const TensorSpec& s : model_.tables.buffers.specs()) {
      if (s.name.rfind(prefix, 0) != 0) continue;
      const std::vector<double> gpu(running.begin() + s.offset,
                                    running.begin() + s.offset + s.size);
      const std::vector<double> ref(ref_buffers_.begin() + s.offset,
                                    ref_buffers_.begin() + s.offset + s.size);
      EXPECT_LE(relative_error(gpu, ref), kForwardTolerance) << s.name;
    }
  }

  RandomModel model_;
  std::unique_ptr<layers::ModelArenas> arenas_;
  std::unique_ptr<layers::Workspace> ws_;
  LayerShape shape_{};
  std::vector<double> ref_gradients_, ref_buffers_;
};

// Kernels: matmul, matmul_bias, conv_backward_bias, batch_sum_forward (weight gradient over B).
TEST_P(LayerTest, PointCnIdentityAndConvShortcut) {
  const std::uint32_t B = shape_.batch, N = shape_.points, C = 12;
  for (const std::string name : {"weights_init.l1_1.0", "weights_iter.0.l1_2.0"}) {
    for (bool training : {false, true}) {
      SCOPED_TRACE(name + (training ? " training" : " eval"));
      reset_state();
      const auto ref_layer = reference::PointCN::find(model_.tables, name);
      const std::uint32_t cin = static_cast<std::uint32_t>(ref_layer.c_in());
      const auto x = random_vector<double>(B * cin * N, 31, -2.0, 3.0);
      const auto d_out = random_vector<double>(B * C * N, 32);
      std::vector<double> out(B * C * N), dx(B * cin * N);
      reference::PointCNSaved<double> saved;
      reference::pointcn_forward(out.data(), x.data(), ref_layer, ref_arenas(), B, N, training,
                                 saved);
      if (training) {
        reference::pointcn_backward(dx.data(), d_out.data(), x.data(), ref_layer, ref_arenas(), B,
                                    N, saved);
      }
      layers::PointCnLayer layer(ctx(), *arenas_, name, B, N);
      rt::Buffer x_d = device(x), out_d = zeros(out.size()), dout_d = device(d_out);
      rt::Buffer dx_d = zeros(dx.size());
      rt::Graph g(ctx());
      layers::Recorder r(g, tuning_, placeholder_);
      layer.forward(r, *ws_, map(x_d, B, cin, N), training, map(out_d, B, C, N));
      if (training) layer.backward(r, *ws_, map(x_d, B, cin, N), map(dout_d, B, C, N), map(dx_d, B, cin, N));
      g.run();
      EXPECT_LE(relative_error(host(out_d), out), kForwardTolerance);
      expect_running_match(name);
      if (!training) continue;
      EXPECT_LE(relative_error(host(dx_d), dx), kGradientTolerance);
      expect_tensors_match(name);
    }
  }
}

// Kernels: softmax_rows_forward, softmax_rows_backward_input, matmul_compensated_divided.
TEST_P(LayerTest, DiffPool) {
  const std::uint32_t B = shape_.batch, N = shape_.points, C = 12, K = 7;
  for (bool training : {false, true}) {
    SCOPED_TRACE(training ? "training" : "eval");
    reset_state();
    const std::string name = "weights_init.down1";
    const auto ref_layer = reference::DiffPool::find(model_.tables, name);
    const auto x = random_vector<double>(B * C * N, 41, -2.0, 3.0);
    const auto d_out = random_vector<double>(B * C * K, 42);
    std::vector<double> out(B * C * K), dx(B * C * N);
    reference::DiffPoolSaved<double> saved;
    reference::diff_pool_forward(out.data(), x.data(), ref_layer, ref_arenas(), B, N, training,
                                 saved);
    if (training) {
      reference::diff_pool_backward(dx.data(), d_out.data(), x.data(), ref_layer, ref_arenas(), B,
                                    N, saved);
    }
    layers::DiffPoolLayer layer(ctx(), *arenas_, name, B, N);
    rt::Buffer x_d = device(x), out_d = zeros(out.size()), dout_d = device(d_out);
    rt::Buffer dx_d = zeros(dx.size());
    rt::Graph g(ctx());
    layers::Recorder r(g, tuning_, placeholder_);
    layer.forward(r, *ws_, map(x_d, B, C, N), training, map(out_d, B, C, K));
    if (training) {
      layer.backward(r, *ws_, map(x_d, B, C, N), map(dout_d, B, C, K), map(dx_d, B, C, N), false);
    }
    g.run();
    EXPECT_LE(relative_error(host(out_d), out), kForwardTolerance);
    expect_running_match(name);
    if (!training) continue;
    EXPECT_LE(relative_error(host(dx_d), dx), kGradientTolerance);
    expect_tensors_match(name);
  }
}

// The unpool writes into, and reads its gradient from, the second half of a 2C-channel map (the
// l1_2 concatenation), so the strided matmul views are exercised too.
// Kernels: softmax_columns_forward, softmax_columns_backward_input, matmul_compensated_divided.
TEST_P(LayerTest, DiffUnpoolIntoConcatenation) {
  const std::uint32_t B = shape_.batch, N = shape_.points, C = 12, K = 7;
  for (bool training : {false, true}) {
    SCOPED_TRACE(training ? "training" : "eval");
    reset_state();
    const std::string name = "weights_init.up1";
    const auto ref_layer = reference::DiffUnpool::find(model_.tables, name);
    const auto x_up = random_vector<double>(B * C * N, 51, -2.0, 3.0);
    const auto x_down = random_vector<double>(B * C * K, 52);
    const auto d_wide = random_vector<double>(B * 2 * C * N, 53);
    std::vector<double> d_out(B * C * N);
    for (std::uint32_t b = 0; b < B; ++b)
      for (std::uint32_t i = 0; i < C * N; ++i) d_out[b * C * N + i] = d_wide[(2 * b + 1) * C * N + i];
    std::vector<double> out(B * C * N), d_up(B * C * N), d_down(B * C * K);
    reference::DiffUnpoolSaved<double> saved;
    reference::diff_unpool_forward(out.data(), x_up.data(), x_down.data(), ref_layer, ref_arenas(),
                                   B, N, training, saved);
    if (training) {
      reference::diff_unpool_backward(d_up.data(), d_down.data(), d_out.data(), x_down.data(),
                                      ref_layer, ref_arenas(), B, N, saved);
    }
    layers::DiffUnpoolLayer layer(ctx(), *arenas_, name, B, N);
    rt::Buffer up_d = device(x_up), down_d = device(x_down), wide_d = zeros(B * 2 * C * N);
    rt::Buffer dwide_d = device(d_wide), dup_d = zeros(d_up.size()), ddown_d = zeros(d_down.size());
    rt::Graph g(ctx());
    layers::Recorder r(g, tuning_, placeholder_);
    layer.forward(r, *ws_, map(up_d, B, C, N), map(down_d, B, C, K), training,
                  map(wide_d, B, 2 * C, N), C);
    if (training) {
      layer.backward(r, *ws_, map(up_d, B, C, N), map(down_d, B, C, K), map(dwide_d, B, 2 * C, N), C,
                     map(dup_d, B, C, N), map(ddown_d, B, C, K));
    }
    g.run();
    const auto wide = host(wide_d);
    std::vector<double> gpu_out(B * C * N), first_half_max(1, 0.0);
    for (std::uint32_t b = 0; b < B; ++b)
      for (std::uint32_t i = 0; i < C * N; ++i) {
        gpu_out[b * C * N + i] = wide[(2 * b + 1) * C * N + i];
        first_half_max[0] = std::max(first_half_max[0], std::abs(double(wide[2 * b * C * N + i])));
      }
    EXPECT_LE(relative_error(gpu_out, out), kForwardTolerance);
    EXPECT_EQ(first_half_max[0], 0.0) << "the unpool wrote outside its channel range";
    expect_running_match(name);
    if (!training) continue;
    EXPECT_LE(relative_error(host(dup_d), d_up), kGradientTolerance);
    EXPECT_LE(relative_error(host(ddown_d), d_down), kGradientTolerance);
    expect_tensors_match(name);
  }
}

// Kernels: transpose_forward, concat_forward (channel copies of the residual).
TEST_P(LayerTest, OaFilter) {
  const std::uint32_t B = shape_.batch, C = 12, K = 7;
  for (bool training : {false, true}) {
    SCOPED_TRACE(training ? "training" : "eval");
    reset_state();
    const std::string name = "weights_iter.0.l2.0";
    const auto ref_layer = reference::OAFilter::find(model_.tables, name);
    const auto x = random_vector<double>(B * C * K, 61, -2.0, 3.0);
    const auto d_out = random_vector<double>(B * C * K, 62);
    std::vector<double> out(B * C * K), dx(B * C * K);
    reference::OAFilterSaved<double> saved;
    reference::oafilter_forward(out.data(), x.data(), ref_layer, ref_arenas(), B, training, saved);
    if (training) {
      reference::oafilter_backward(dx.data(), d_out.data(), ref_layer, ref_arenas(), B, saved);
    }
    layers::OaFilterLayer layer(ctx(), *arenas_, name, B);
    rt::Buffer x_d = device(x), out_d = zeros(out.size()), dout_d = device(d_out);
    rt::Buffer dx_d = zeros(dx.size());
    rt::Graph g(ctx());
    layers::Recorder r(g, tuning_, placeholder_);
    layer.forward(r, *ws_, map(x_d, B, C, K), training, map(out_d, B, C, K));
    if (training) layer.backward(r, *ws_, map(x_d, B, C, K), map(dout_d, B, C, K), map(dx_d, B, C, K));
    g.run();
    EXPECT_LE(relative_error(host(out_d), out), kForwardTolerance);
    expect_running_match(name);
    if (!training) continue;
    EXPECT_LE(relative_error(host(dx_d), dx), kGradientTolerance);
    expect_tensors_match(name);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, LayerTest,
                         ::testing::Values(LayerShape{1, 37}, LayerShape{2, 70}));

}  // namespace
}  // namespace oanet::test
