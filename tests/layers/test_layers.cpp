// Every layer of the network on the GPU (layers/*_layer) against the CPU reference's layer of the
// same name in double precision, forward in eval and training mode (output and running
// statistics) and backward in training mode (input gradient and every parameter gradient of the
// layer), on small odd shapes: C = 12, K = 7 clusters (not a power of two), N = 37, 70 and 36
// points (not multiples of any workgroup size; 36 is a multiple of 4, so the row kernels read and
// write quads: 9 per row), B = 1 and 2, in every precision mode (fast: plain matmuls with the norm
// chain fused into the operand load, float statistics from compensated sums, chunked pooling
// sums; exact: compensated; half: fast with the layer's input, output and inner maps in float16,
// the reference given the same float16-rounded inputs). Each test draws its inputs and upstream
// gradient into a LayerRun
// (LayerTest::start_run), calls the reference and records the GPU layer on its tensors, and
// LayerTest::expect_run_matches runs the graph and makes every comparison.
//
// Tolerances (relative, max|gpu − ref| / max|ref|): forward 1e-4 — float32 matmuls and two-pass
// statistics err by ~1e-6 per layer, amplified by the normalizations of a unit chain by ≲ 10²;
// gradients 1e-3 — backward goes through twice the number of normalizations (three mean
// subtractions each). A gradient whose exact value is ~0 (a conv bias feeding an InstanceNorm) is
// measured against 1e-3 of the layer's largest gradient, as the parity fixtures do. Half mode:
// forward 2e-3 = 4·2⁻¹¹ (the output and the inner maps are each rounded to float16, 2⁻¹¹
// relative, and the inner ones pass through a normalization) and gradients 3e-3; the largest
// measured on lavapipe were 5.1e-4 (forward), 8.8e-4 (gradients) and 6.2e-5 (running statistics).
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
#include "tests/layers/gpu_test_support.h"
#include "tests/layers/random_model.h"

namespace oanet::test {
namespace {

constexpr double kForwardTolerance = 1e-4;
constexpr double kGradientTolerance = 1e-3;
constexpr double kHalfForwardTolerance = 2e-3;
constexpr double kHalfGradientTolerance = 3e-3;

struct LayerShape {
  std::uint32_t batch, points;
  bool storage = false;  // the storage-buffer modules even where the device's are texels
};

ModelConfig small_config() {
  ModelConfig c;
  c.net_channels = 12;
  c.clusters = 7;
  c.net_depth = 4;  // two stages of depth 2: one block per part
  c.iter_num = 1;
  return c;
}

// A layer input on the host and its feature-map shape.
struct HostInput {
  std::vector<double> values;  // B×channels×length
  std::uint32_t channels, length;
};

// Where a layer writes: channels [offset, offset + channels) of a B×total_channels×length map
// (total_channels > channels only where the layer writes into a concatenation).
struct OutputSpec {
  std::uint32_t channels, length;
  std::uint32_t offset = 0, total_channels = 0;  // 0: channels
  std::uint32_t total() const { return total_channels == 0 ? channels : total_channels; }
};

// One case's tensors on both sides and the graph its GPU layer is recorded into. The upstream
// gradient spans the whole output map; the reference gets the layer's channels of it.
class LayerRun {
 public:
  // Reference side (host, double).
  const double* x(std::size_t i) const { return inputs_[i].values.data(); }  // like inputs[i]
  double* dx(std::size_t i) { return dx_[i].data(); }                        // like inputs[i]
  double* out() { return out_.data(); }                                      // B×C×L
  const double* d_out() const { return d_out_.data(); }                      // B×C×L
  // GPU side. The maps name the buffers where they are now (a graph resolves them as it records).
  const layers::Recorder& rec() const { return *recorder_; }
  // The inputs and the output are stored maps (float16 in half mode); gradients are float32.
  layers::FeatureMap x_map(std::size_t i) const { return input_map(x_d_[i], i, maps_); }
  layers::FeatureMap dx_map(std::size_t i) const {  // zeroed
    return input_map(dx_d_[i], i, rt::Element::kFloat32);
  }
  layers::FeatureMap out_map() const { return output_map(out_d_, maps_); }  // B×total×L, zeroed
  layers::FeatureMap d_out_map() const {                                    // B×total×L
    return output_map(d_out_d_, rt::Element::kFloat32);
  }

 private:
  friend class LayerTest;
  layers::FeatureMap input_map(const rt::Buffer& b, std::size_t i, rt::Element element) const {
    return {rt::element_range(b, element, 0, inputs_[i].values.size()), batch_, inputs_[i].channels,
            inputs_[i].length};
  }
  layers::FeatureMap output_map(const rt::Buffer& b, rt::Element element) const {
    return {rt::element_range(b, element, 0, std::uint64_t(batch_) * spec_.total() * spec_.length),
            batch_, spec_.total(), spec_.length};
  }

  std::uint32_t batch_ = 0;
  rt::Element maps_ = rt::Element::kFloat32;
  std::vector<HostInput> inputs_;
  OutputSpec spec_{};
  std::vector<std::vector<double>> dx_;  // reference input gradients, like inputs_
  std::vector<double> out_, d_out_;      // reference output and upstream gradient, B×C×L
  std::vector<rt::Buffer> x_d_, dx_d_;   // like inputs_
  rt::Buffer out_d_, d_out_d_;           // B×total×L
  // After the buffers: a graph must not outlive the buffers it names.
  std::unique_ptr<rt::Graph> graph_;
  std::unique_ptr<layers::Recorder> recorder_;
};

class LayerTest : public GpuLayerTest, public ::testing::WithParamInterface<LayerShape> {
 protected:
  void SetUp() override {
    GpuLayerTest::SetUp();
    if (GetParam().storage) tuning_.texels = false;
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
        ctx(),
        layers::workspace_sizes(model_.config, shape_.batch, shape_.points,
                                layers::Precision::kExact),  // every mode's scratch
        layers::map_element(precision_));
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

  // |body|(training) in eval, then in training mode, each from a fresh state, in every precision
  // mode the device runs (start_run records with precision_).
  void for_each_mode(const std::function<void(bool)>& body) {
    for (layers::Precision precision :
         {layers::Precision::kExact, layers::Precision::kFast, layers::Precision::kHalf}) {
      if (precision == layers::Precision::kHalf && !ctx().device().supports_float16()) continue;
      for (bool training : {false, true}) {
        SCOPED_TRACE(layers::precision_name(precision) + (training ? ", training" : ", eval"));
        precision_ = precision;
        reset_state();
        body(training);
      }
    }
  }

  // The tensors of a case at the parameterized batch size: |inputs|, a layer output as |spec|
  // says, and the upstream gradient |d_out| over the whole output map (B×total×length).
  LayerRun start_run(std::vector<HostInput> inputs, const OutputSpec& spec,
                     const std::vector<double>& d_out) {
    const std::uint32_t B = shape_.batch, L = spec.length, total = spec.total();
    LayerRun run;
    run.batch_ = B;
    run.spec_ = spec;
    run.out_.resize(B * spec.channels * L);
    run.d_out_ = channel_range(d_out, spec);
    run.maps_ = layers::map_element(precision_);
    for (HostInput& input : inputs) {
      run.dx_.emplace_back(input.values.size());
      run.x_d_.push_back(run.maps_ == rt::Element::kFloat16 ? device_half(input.values)
                                                            : device(input.values));
      run.dx_d_.push_back(zeros(input.values.size()));
    }
    run.inputs_ = std::move(inputs);
    run.out_d_ = zeros(B * total * L);
    run.d_out_d_ = device(d_out);
    run.graph_ = std::make_unique<rt::Graph>(ctx());
    run.recorder_ =
        std::make_unique<layers::Recorder>(*run.graph_, tuning_, placeholder_, precision_);
    return run;
  }

  // Runs what was recorded on |run| and compares with what the reference wrote into it: the
  // output (and that nothing outside its channel range was written) and the running statistics
  // of layer |name|, and in training every input gradient and the layer's parameter gradients.
  void expect_run_matches(LayerRun& run, const std::string& name, bool training) {
    run.graph_->run();
    const bool half = run.maps_ == rt::Element::kFloat16;
    const double forward = half ? kHalfForwardTolerance : kForwardTolerance;
    const double gradient = half ? kHalfGradientTolerance : kGradientTolerance;
    const std::size_t out_count = std::size_t(shape_.batch) * run.spec_.total() * run.spec_.length;
    const auto gpu_out = half ? host_half(run.out_d_, out_count) : host(run.out_d_);
    const std::vector<double> wide(gpu_out.begin(), gpu_out.begin() + out_count);
    EXPECT_LE(relative_error(channel_range(wide, run.spec_), run.out_), forward);
    EXPECT_EQ(largest_outside(wide, run.spec_), 0.0) << "the layer wrote outside its channel range";
    expect_running_match(name, forward);
    if (!training) return;
    for (std::size_t i = 0; i < run.inputs_.size(); ++i) {
      EXPECT_LE(relative_error(host(run.dx_d_[i]), run.dx_[i]), gradient) << "input " << i;
    }
    expect_tensors_match(name, gradient);
  }

  // The layer's channels of the B×total×length map |v|, as a B×channels×length map.
  std::vector<double> channel_range(const std::vector<double>& v, const OutputSpec& spec) const {
    const std::uint32_t size = spec.channels * spec.length;  // one sample's channels
    std::vector<double> range(shape_.batch * size);
    for (std::uint32_t b = 0; b < shape_.batch; ++b)
      for (std::uint32_t i = 0; i < size; ++i)
        range[b * size + i] = v[(b * spec.total() + spec.offset) * spec.length + i];
    return range;
  }
  // max |v| over the channels of the B×total×length map |v| that are not the layer's.
  double largest_outside(const std::vector<double>& v, const OutputSpec& spec) const {
    double largest = 0;
    for (std::uint32_t b = 0; b < shape_.batch; ++b)
      for (std::uint32_t ch = 0; ch < spec.total(); ++ch) {
        if (ch >= spec.offset && ch < spec.offset + spec.channels) continue;
        for (std::uint32_t p = 0; p < spec.length; ++p)
          largest = std::max(largest, std::abs(v[(b * spec.total() + ch) * spec.length + p]));
      }
    return largest;
  }

  // Every parameter gradient and running statistic whose name starts with |prefix|.
  void expect_tensors_match(const std::string& prefix, double tolerance) {
    const auto grads = arenas_->download_gradients();
    double largest = 0;
    for (double g : ref_gradients_) largest = std::max(largest, std::abs(g));
    for (const TensorSpec& s : model_.tables.parameters.specs()) {
      if (s.name.rfind(prefix, 0) != 0) continue;
      const std::vector<double> gpu(grads.begin() + s.offset, grads.begin() + s.offset + s.size);
      const std::vector<double> ref(ref_gradients_.begin() + s.offset,
                                    ref_gradients_.begin() + s.offset + s.size);
      EXPECT_LE(relative_error(gpu, ref, 1e-3 * largest), tolerance) << s.name;
    }
  }
  void expect_running_match(const std::string& prefix, double tolerance) {
    const auto running = arenas_->download_running();
    for (const TensorSpec& s : model_.tables.buffers.specs()) {
      if (s.name.rfind(prefix, 0) != 0) continue;
      const std::vector<double> gpu(running.begin() + s.offset,
                                    running.begin() + s.offset + s.size);
      const std::vector<double> ref(ref_buffers_.begin() + s.offset,
                                    ref_buffers_.begin() + s.offset + s.size);
      EXPECT_LE(relative_error(gpu, ref), tolerance) << s.name;
    }
  }

  RandomModel model_;
  std::unique_ptr<layers::ModelArenas> arenas_;
  std::unique_ptr<layers::Workspace> ws_;
  LayerShape shape_{};
  layers::Precision precision_ = layers::Precision::kExact;
  std::vector<double> ref_gradients_, ref_buffers_;
};

// Kernels: matmul, matmul_bias, conv_backward_bias, batch_sum_forward (weight gradient over B).
// In the fast mode (every case runs in both): norm_affine_forward, matmul_bias_affine_relu and, in
// backward, matmul_affine_relu (dW), against the double reference on N = 37 and 70 points, no
// multiple of any workgroup size.
TEST_P(LayerTest, PointCnIdentityAndConvShortcut) {
  const std::uint32_t B = shape_.batch, N = shape_.points, C = 12;
  for (const std::string name : {"weights_init.l1_1.0", "weights_iter.0.l1_2.0"}) {
    SCOPED_TRACE(name);
    for_each_mode([&](bool training) {
      const auto ref_layer = reference::PointCN::find(model_.tables, name);
      const std::uint32_t cin = static_cast<std::uint32_t>(ref_layer.c_in());
      LayerRun run = start_run({{random_vector<double>(B * cin * N, 31, -2.0, 3.0), cin, N}},
                               {C, N}, random_vector<double>(B * C * N, 32));
      reference::PointCNSaved<double> saved;
      reference::pointcn_forward(run.out(), run.x(0), ref_layer, ref_arenas(), B, N, training,
                                 saved);
      layers::PointCnLayer layer(ctx(), *arenas_, name, B, N, layers::map_element(precision_));
      layer.forward(run.rec(), *ws_, run.x_map(0), training, run.out_map());
      if (training) {
        reference::pointcn_backward(run.dx(0), run.d_out(), run.x(0), ref_layer, ref_arenas(), B,
                                    N, saved);
        layer.backward(run.rec(), *ws_, run.x_map(0), run.d_out_map(), run.dx_map(0));
      }
      expect_run_matches(run, name, training);
    });
  }
}

// Kernels: diff_pool_softmax_forward, diff_pool_softmax_backward_input, matmul_compensated_pair
// (exact), matmul_divisor (fast: e's float alone), matmul_pair (half).
TEST_P(LayerTest, DiffPool) {
  const std::uint32_t B = shape_.batch, N = shape_.points, C = 12, K = 7;
  const std::string name = "weights_init.down1";
  for_each_mode([&](bool training) {
    LayerRun run = start_run({{random_vector<double>(B * C * N, 41, -2.0, 3.0), C, N}}, {C, K},
                             random_vector<double>(B * C * K, 42));
    const auto ref_layer = reference::DiffPool::find(model_.tables, name);
    reference::DiffPoolSaved<double> saved;
    reference::diff_pool_forward(run.out(), run.x(0), ref_layer, ref_arenas(), B, N, training,
                                 saved);
    layers::DiffPoolLayer layer(ctx(), *arenas_, name, B, N);
    layer.forward(run.rec(), *ws_, run.x_map(0), training, run.out_map());
    if (training) {
      reference::diff_pool_backward(run.dx(0), run.d_out(), run.x(0), ref_layer, ref_arenas(), B,
                                    N, saved);
      layer.backward(run.rec(), *ws_, run.x_map(0), run.d_out_map(), run.dx_map(0), layers::Store::kOverwrite);
    }
    expect_run_matches(run, name, training);
  });
}

// The unpool writes into, and reads its gradient from, the second half of a 2C-channel map (the
// l1_2 concatenation), so the strided matmul views are exercised too.
// Kernels: diff_unpool_softmax_forward, diff_unpool_softmax_backward_input,
// matmul_compensated_pair (exact), matmul_pair (fast, half).
TEST_P(LayerTest, DiffUnpoolIntoConcatenation) {
  const std::uint32_t B = shape_.batch, N = shape_.points, C = 12, K = 7;
  const std::string name = "weights_init.up1";
  for_each_mode([&](bool training) {
    LayerRun run = start_run({{random_vector<double>(B * C * N, 51, -2.0, 3.0), C, N},  // x_up
                              {random_vector<double>(B * C * K, 52), C, K}},            // x_down
                             {.channels = C, .length = N, .offset = C, .total_channels = 2 * C},
                             random_vector<double>(B * 2 * C * N, 53));
    const auto ref_layer = reference::DiffUnpool::find(model_.tables, name);
    reference::DiffUnpoolSaved<double> saved;
    reference::diff_unpool_forward(run.out(), run.x(0), run.x(1), ref_layer, ref_arenas(), B, N,
                                   training, saved);
    layers::DiffUnpoolLayer layer(ctx(), *arenas_, name, B, N);
    layer.forward(run.rec(), *ws_, run.x_map(0), run.x_map(1), training, run.out_map(), C);
    if (training) {
      reference::diff_unpool_backward(run.dx(0), run.dx(1), run.d_out(), run.x(1), ref_layer,
                                      ref_arenas(), B, N, saved);
      layer.backward(run.rec(), *ws_, run.x_map(0), run.x_map(1), run.d_out_map(), C,
                     run.dx_map(0), run.dx_map(1));
    }
    expect_run_matches(run, name, training);
  });
}

// Kernels: transpose_forward, concat_forward (channel copies of the residual).
TEST_P(LayerTest, OaFilter) {
  const std::uint32_t B = shape_.batch, C = 12, K = 7;
  const std::string name = "weights_iter.0.l2.0";
  for_each_mode([&](bool training) {
    LayerRun run = start_run({{random_vector<double>(B * C * K, 61, -2.0, 3.0), C, K}}, {C, K},
                             random_vector<double>(B * C * K, 62));
    const auto ref_layer = reference::OAFilter::find(model_.tables, name);
    reference::OAFilterSaved<double> saved;
    reference::oafilter_forward(run.out(), run.x(0), ref_layer, ref_arenas(), B, training, saved);
    layers::OaFilterLayer layer(ctx(), *arenas_, name, B, layers::map_element(precision_));
    layer.forward(run.rec(), *ws_, run.x_map(0), training, run.out_map());
    if (training) {
      reference::oafilter_backward(run.dx(0), run.d_out(), ref_layer, ref_arenas(), B, saved);
      layer.backward(run.rec(), *ws_, run.x_map(0), run.d_out_map(), run.dx_map(0));
    }
    expect_run_matches(run, name, training);
  });
}

INSTANTIATE_TEST_SUITE_P(Shapes, LayerTest,
                         ::testing::Values(LayerShape{1, 37}, LayerShape{2, 70},
                                           LayerShape{2, 36}, LayerShape{2, 36, true}));

}  // namespace
}  // namespace oanet::test
