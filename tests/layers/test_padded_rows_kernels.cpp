// The kernels that read a row of N points, over rows padded to whole quads (a forward graph's
// layout, layers/feature_map.h: row (b, c) at (b·C + c)·quad_pitch(N)) against the same kernels
// over packed rows: the same bits in every value of the first N elements of each row, with the
// padding NaN, so a padding element read into a value would show. Lengths 37 and 1001 (not
// multiples of 4: the padded rows run the QUADS modules, masking each row's last quad, where
// packed rows run the element modules) and 150, B = 1 and 3, through the texel and the storage
// modules.
//
// Why equal bits, though the QUADS modules split a row among the invocations otherwise: the sums
// they differ in are compensated (float pairs, ~48 bits), so the split moves a rounded float only
// where the pair lies on a rounding boundary (the one value not rounded, the pooling softmax's
// normalizer pair, differs in its low half); the statistics kernels of the exact mode
// (channel_stats_forward) and the Gram matrix split a row the same way in both layouts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "layers/diff_pool_layer.h"
#include "layers/eight_point_ops.h"
#include "layers/norm_ops.h"
#include "layers/pointwise_ops.h"
#include "tests/layers/gpu_test_support.h"

namespace oanet::test {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Rows {
  std::uint32_t batch, channels, length;
  bool storage = false;  // the storage-buffer modules even where the device's are texels
};

class PaddedRowsKernels : public GpuLayerTest, public ::testing::WithParamInterface<Rows> {
 protected:
  void SetUp() override {
    GpuLayerTest::SetUp();
    if (GetParam().storage) tuning_.texels = false;
  }
  std::uint32_t pitch() const { return layers::quad_pitch(GetParam().length); }
  std::size_t rows() const { return std::size_t(GetParam().batch) * GetParam().channels; }
  // |packed| (rows of L) laid out with rows pitch() apart, the padding |fill|.
  std::vector<float> padded(const std::vector<float>& packed, float fill = kNaN) const {
    const std::size_t len = GetParam().length;
    std::vector<float> out(packed.size() / len * pitch(), fill);
    for (std::size_t r = 0; r < packed.size() / len; ++r)
      std::copy(packed.begin() + r * len, packed.begin() + (r + 1) * len,
                out.begin() + r * pitch());
    return out;
  }
  // The first L elements of every row of a map with rows pitch() apart.
  std::vector<float> unpadded(const std::vector<float>& stored, std::size_t rows) const {
    const std::size_t len = GetParam().length;
    std::vector<float> out;
    for (std::size_t r = 0; r < rows; ++r)
      out.insert(out.end(), stored.begin() + r * pitch(), stored.begin() + r * pitch() + len);
    return out;
  }
  layers::FeatureMap packed_map(const rt::Buffer& b, std::uint32_t channels) const {
    return {rt::whole(b), GetParam().batch, channels, GetParam().length};
  }
  layers::FeatureMap padded_map(const rt::Buffer& b, std::uint32_t channels) const {
    return {rt::whole(b), GetParam().batch, channels, GetParam().length, pitch()};
  }
};

// One norm chain's tensors and statistics.
struct Chain {
  rt::Buffer gamma, beta, d_gamma, d_beta, running_mean, running_var;
  layers::NormStats stats;
  layers::NormChain chain;
};

// Kernels: instance_norm_moments_forward, norm_affine_forward (fast), channel_stats_forward,
// norm_relu_forward (exact); eval and training mode, with and without the InstanceNorm.
TEST_P(PaddedRowsKernels, NormStatisticsIgnoreThePadding) {
  const std::uint32_t B = GetParam().batch, C = GetParam().channels, L = GetParam().length;
  const std::vector<float> x = random_vector<float>(rows() * L, 31, -3.0, 5.0);
  for (layers::Precision precision : {layers::Precision::kFast, layers::Precision::kExact}) {
    for (bool training : {false, true}) {
      for (layers::Norms norms : {layers::Norms::kInstanceAndBatch, layers::Norms::kBatch}) {
        SCOPED_TRACE(std::string(layers::precision_name(precision)) +
                     (training ? ", training" : ", eval") +
                     (norms == layers::Norms::kBatch ? ", BatchNorm only" : ""));
        use_precision(precision);
        auto chain = [&] {
          Chain c{device(random_vector<float>(C, 32, 0.5, 1.5)),
                  device(random_vector<float>(C, 33, -0.5, 0.5)),
                  zeros(C),
                  zeros(C),
                  device(random_vector<float>(C, 34, -0.2, 0.2)),
                  device(random_vector<float>(C, 35, 0.5, 2.0)),
                  layers::allocate_norm_stats(ctx(), B, C, norms),
                  {}};
          c.chain = {norms,
                     {rt::whole(c.gamma), rt::whole(c.beta), rt::whole(c.d_gamma),
                      rt::whole(c.d_beta), rt::whole(c.running_mean), rt::whole(c.running_var)}};
          return c;
        };
        Chain packed = chain(), padded_chain = chain();
        rt::Buffer x_packed = device(x), x_padded = device(padded(x));
        rt::Buffer y_packed = zeros(x.size()), y_padded = zeros(rows() * pitch());
        if (rec().fast()) {
          layers::record_norm_affine(rec(), packed.chain, packed_map(x_packed, C), packed.stats,
                                     training);
          layers::record_norm_affine(rec(), padded_chain.chain, padded_map(x_padded, C),
                                     padded_chain.stats, training);
        } else {
          layers::record_norm_relu_forward(rec(), packed.chain, packed_map(x_packed, C),
                                           packed.stats, training, packed_map(y_packed, C));
          layers::record_norm_relu_forward(rec(), padded_chain.chain, padded_map(x_padded, C),
                                           padded_chain.stats, training, padded_map(y_padded, C));
        }
        run();
        if (rec().fast())
          EXPECT_EQ(host(padded_chain.stats.affine), host(packed.stats.affine));
        else
          EXPECT_EQ(unpadded(host(y_padded), rows()), host(y_packed));
        if (norms == layers::Norms::kInstanceAndBatch) {
          EXPECT_EQ(host(padded_chain.stats.in_mean), host(packed.stats.in_mean));
          EXPECT_EQ(host(padded_chain.stats.in_var), host(packed.stats.in_var));
        }
        if (training) {  // the batch statistics, written in training mode only
          EXPECT_EQ(host(padded_chain.stats.bn_mean), host(packed.stats.bn_mean));
          EXPECT_EQ(host(padded_chain.stats.bn_var), host(packed.stats.bn_var));
        }
        EXPECT_EQ(host(padded_chain.running_mean), host(packed.running_mean));
        EXPECT_EQ(host(padded_chain.running_var), host(packed.running_var));
      }
    }
  }
}

// Kernel: diff_pool_softmax_forward (C = the K rows of each sample). The padding of e and s
// becomes 0.
TEST_P(PaddedRowsKernels, PoolSoftmaxIgnoresThePadding) {
  const std::uint32_t K = GetParam().channels, L = GetParam().length;
  std::vector<float> z = random_vector<float>(rows() * L, 41, -30.0, 30.0);
  for (std::size_t i = 0; i < z.size(); i += 7) z[i] -= 150.0f;  // far below the maximum
  rt::Buffer z_packed = device(z), lo_packed = zeros(z.size()), s_packed = zeros(z.size());
  rt::Buffer z_padded = device(padded(z)), lo_padded = device(padded(z)),
             s_padded = device(padded(z));
  rt::Buffer norm_packed = zeros(2 * rows()), norm_padded = zeros(2 * rows());
  const layers::FeatureMap s_packed_map = packed_map(s_packed, K),
                           s_padded_map = padded_map(s_padded, K);
  const layers::FeatureMap lo_packed_map = packed_map(lo_packed, K),
                           lo_padded_map = padded_map(lo_padded, K);
  layers::record_diff_pool_softmax(rec(), packed_map(z_packed, K), &s_packed_map,
                                   rt::whole(norm_packed), &lo_packed_map);
  layers::record_diff_pool_softmax(rec(), padded_map(z_padded, K), &s_padded_map,
                                   rt::whole(norm_padded), &lo_padded_map);
  run();
  // The normalizer pair: the same high half; the low one is a float sum of the L terms' rounding
  // errors (each below 2⁻²⁴ of its term), which the other split rounds otherwise: within
  // L·2⁻⁴⁸ of the sum.
  const std::vector<float> norm = host(norm_padded), norm_expected = host(norm_packed);
  for (std::size_t r = 0; r < rows(); ++r) {
    EXPECT_EQ(norm[2 * r], norm_expected[2 * r]) << "row " << r;
    const double sum = double(norm[2 * r]) + norm[2 * r + 1];
    const double expected = double(norm_expected[2 * r]) + norm_expected[2 * r + 1];
    EXPECT_LE(std::abs(sum - expected), L * 0x1p-48 * expected) << "row " << r;
  }
  for (const auto& [stored, expected] :
       {std::pair{&z_padded, &z_packed}, std::pair{&lo_padded, &lo_packed},
        std::pair{&s_padded, &s_packed}}) {
    const std::vector<float> values = host(*stored);
    EXPECT_EQ(unpadded(values, rows()), host(*expected));
    for (std::size_t r = 0; r < rows(); ++r)
      for (std::size_t i = L; i < pitch(); ++i)
        EXPECT_EQ(values[r * pitch() + i], 0.0f) << "row " << r << ", padding element " << i;
  }
}

// Kernels: stage_input_forward, gram_forward, episym_forward with the per-point vectors (the
// previous stage's weights and residual, the stage's weights) samples pitch() apart.
TEST_P(PaddedRowsKernels, StageInputGramAndEpisymOverPaddedSamples) {
  const std::uint32_t B = GetParam().batch, N = GetParam().length;
  const std::uint32_t P = pitch(), cin = 8;
  const std::vector<float> xs = random_vector<float>(std::size_t(B) * N * 4, 51);
  const std::vector<float> sides = random_vector<float>(std::size_t(B) * N * 2, 52);
  const std::vector<float> residual = random_vector<float>(std::size_t(B) * N, 53);
  const std::vector<float> w = random_vector<float>(std::size_t(B) * N, 54, -0.2, 1.0);
  std::vector<float> e(std::size_t(B) * 9);
  for (std::uint32_t b = 0; b < B; ++b) {
    const float m[9] = {0, -1, 0.001f * float(b), 1, 0, -0.002f, 0.0003f, 0.002f, 0};
    for (int k = 0; k < 9; ++k) e[9 * b + k] = m[k] / std::sqrt(2.0f);
  }
  // Per-sample vectors with the padding of the rows of a B×1×N map.
  const auto per_sample = [&](const std::vector<float>& v) {
    std::vector<float> out(std::size_t(B) * P, kNaN);
    for (std::uint32_t b = 0; b < B; ++b)
      std::copy(v.begin() + std::size_t(b) * N, v.begin() + std::size_t(b + 1) * N,
                out.begin() + std::size_t(b) * P);
    return out;
  };
  rt::Buffer xs_d = device(xs), sides_d = device(sides), e_d = device(e);
  rt::Buffer r_packed = device(residual), w_packed = device(w);
  rt::Buffer r_padded = device(per_sample(residual)), w_padded = device(per_sample(w));
  rt::Buffer in_packed = zeros(std::size_t(B) * cin * N);
  rt::Buffer in_padded = device(std::vector<float>(std::size_t(B) * cin * P, kNaN));
  rt::Buffer gram_packed = zeros(std::size_t(B) * layers::kGramValues),
             gram_padded = zeros(std::size_t(B) * layers::kGramValues);
  rt::Buffer d_packed = zeros(std::size_t(B) * N),
             d_padded = device(std::vector<float>(std::size_t(B) * P, -7.0f));
  layers::record_stage_input(rec(), rt::whole(xs_d), rt::whole(sides_d), 2, rt::whole(r_packed),
                             rt::whole(w_packed), true, packed_map(in_packed, cin));
  layers::record_stage_input(rec(), rt::whole(xs_d), rt::whole(sides_d), 2, rt::whole(r_padded),
                             rt::whole(w_padded), true, padded_map(in_padded, cin));
  layers::record_gram(rec(), rt::whole(xs_d), rt::whole(w_packed), B, N, N, rt::whole(gram_packed));
  layers::record_gram(rec(), rt::whole(xs_d), rt::whole(w_padded), B, N, P, rt::whole(gram_padded));
  layers::record_episym(rec(), rt::whole(xs_d), rt::whole(e_d), B, N, N, rt::whole(d_packed));
  layers::record_episym(rec(), rt::whole(xs_d), rt::whole(e_d), B, N, P, rt::whole(d_padded));
  run();
  // The stage input's padding is 0 (what the first convolution's padding columns start from).
  EXPECT_EQ(host(in_padded), padded(host(in_packed), 0.0f));
  EXPECT_EQ(host(gram_padded), host(gram_packed));
  // The residual fills each sample's first N, the padding untouched.
  EXPECT_EQ(host(d_padded), [&] {
    std::vector<float> expected = per_sample(host(d_packed));
    for (float& v : expected)
      if (std::isnan(v)) v = -7.0f;
    return expected;
  }());
}

INSTANTIATE_TEST_SUITE_P(Shapes, PaddedRowsKernels,
                         ::testing::Values(Rows{1, 5, 37}, Rows{3, 4, 150}, Rows{3, 9, 1001},
                                           Rows{3, 4, 150, true}));

}  // namespace
}  // namespace oanet::test
