// The kernels around the host eight-point step and the losses, against the shared host code the
// CPU reference uses (host/geometry, host/reference): relu(tanh) weights, the Gram matrix XwX and
// its non-zero count, dL/dlogits from a factored dL/dXwX, the episym residual, the classification
// loss sums and gradient, the stage input, the transpose, and one Adam step; N not a multiple of
// any workgroup size, B = 1 and 3.
//
// Tolerances (relative, max|gpu − ref| / max|ref|, ref in double): each weight to 7e-8 of itself
// (tanh rounded within ~0.5 ulp: at most 2⁻²⁴ ≈ 6e-8; measured 5.9e-8); Gram 1e-11 against the exact Gram of the device's float weights (float pairs, ~2⁻⁴⁰) and
// 1e-6 against that of the exact weights (their float rounding); residual 1e-5 and
// dL/dlogits 1e-5 (compensated epipolar constraint, then a few float ops); losses 1e-6; Adam 1e-6
// (4e-6 for v: both sides in float32, PyTorch's and our operation orders differ by a few ulp).
#include <gtest/gtest.h>

#include <cmath>

#include "host/geometry/eight_point.h"
#include "host/geometry/episym.h"
#include "host/geometry/weights.h"
#include "host/reference/adam.h"
#include "host/reference/classification_loss.h"
#include "host/reference/pointwise.h"
#include "layers/eight_point_ops.h"
#include "layers/optimizer_ops.h"
#include "layers/pointwise_ops.h"
#include "tests/layers/gpu_test_support.h"

namespace oanet::test {
namespace {

struct Size {
  std::uint32_t batch, points;
};

class EightPointKernels : public GpuLayerTest, public ::testing::WithParamInterface<Size> {};

// Correspondences near a true E (so most residuals are small, as for inliers) plus noise.
std::vector<float> near_epipolar_points(std::uint32_t batch, std::uint32_t points, std::uint32_t seed) {
  auto xs = random_vector<float>(std::size_t(batch) * points * 4, seed);
  for (std::size_t i = 0; i < std::size_t(batch) * points; ++i) {
    xs[4 * i + 2] = 0.9f * xs[4 * i] + 0.05f * xs[4 * i + 2];  // x2 ≈ x1: a pure-translation pair
    xs[4 * i + 3] = xs[4 * i + 1] + 1e-3f * xs[4 * i + 3];
  }
  return xs;
}

// Kernels: weights_forward, gram_forward, gram_backward_logits.
TEST_P(EightPointKernels, WeightsGramAndBackward) {
  const auto [B, N] = GetParam();
  const auto xs = near_epipolar_points(B, N, 71);
  const auto logits = random_vector<float>(std::size_t(B) * N, 72, -1.0, 2.0);
  std::vector<float> d_gram(std::size_t(B) * 18);
  std::vector<Matrix9d> g(B);
  for (std::uint32_t b = 0; b < B; ++b) {
    // A G of the eigenvector-backward form sym(u eᵀ), u ⟂ e.
    Vector9d e = Vector9d::Random().normalized(), u = Vector9d::Random();
    u -= e * e.dot(u);
    for (int k = 0; k < 9; ++k) {
      d_gram[18 * b + k] = float(u[k]);
      d_gram[18 * b + 9 + k] = float(e[k]);
      e[k] = double(float(e[k]));
      u[k] = double(float(u[k]));
    }
    g[b] = 0.5 * (u * e.transpose() + e * u.transpose());
  }
  rt::Buffer xs_d = device(xs), z_d = device(logits), w_d = zeros(logits.size());
  rt::Buffer gram_d = zeros(std::size_t(B) * layers::kGramValues), dg_d = device(d_gram);
  rt::Buffer dz_d = zeros(logits.size());
  layers::record_weights(rec(), rt::whole(z_d), logits.size(), rt::whole(w_d));
  layers::record_gram(rec(), rt::whole(xs_d), rt::whole(w_d), B, N, N, rt::whole(gram_d));
  layers::record_gram_backward(rec(), rt::whole(xs_d), rt::whole(z_d), rt::whole(dg_d), B, N,
                               rt::whole(dz_d));
  run();
  const auto w = host(w_d), gram = host(gram_d), dz = host(dz_d);
  std::vector<double> w_ref(logits.size()), dz_ref(logits.size());
  for (std::size_t i = 0; i < logits.size(); ++i) w_ref[i] = logits[i] > 0 ? std::tanh(double(logits[i])) : 0.0;
  double worst_weight = 0;  // per weight, relative to itself
  for (std::size_t i = 0; i < w.size(); ++i)
    if (w_ref[i] > 0) worst_weight = std::max(worst_weight, std::abs(w[i] - w_ref[i]) / w_ref[i]);
  EXPECT_LE(worst_weight, 7e-8);
  const std::vector<double> xs_d64(xs.begin(), xs.end());
  for (std::uint32_t b = 0; b < B; ++b) {
    const float* v = gram.data() + layers::kGramValues * b;  // 81 hi, 81 lo, count
    std::vector<double> a(81);
    for (int i = 0; i < 81; ++i) a[i] = double(v[i]) + double(v[81 + i]);
    // Against the exact Gram of the device's own float weights: the pairs' accuracy.
    const std::vector<double> w_gpu(w.begin() + N * b, w.begin() + N * (b + 1));
    const Matrix9d exact = weighted_gram(xs_d64.data() + 4 * N * b, w_gpu.data(), N);
    std::vector<double> r(81), r_exact(81);
    for (int i = 0; i < 81; ++i) r_exact[i] = exact(i / 9, i % 9);
    EXPECT_LE(relative_error(a, r_exact), 1e-11) << "sample " << b;
    const Matrix9d ref = weighted_gram(xs_d64.data() + 4 * N * b, w_ref.data() + N * b, N);
    for (int i = 0; i < 81; ++i) r[i] = ref(i / 9, i % 9);
    EXPECT_LE(relative_error(a, r), 1e-6) << "sample " << b;
    EXPECT_EQ(v[162], float(count_positive_weights(w_ref.data() + N * b, N)));
    std::vector<double> dw(N);
    weighted_gram_backward(xs_d64.data() + 4 * N * b, g[b], N, dw.data());
    const std::vector<double> z(logits.begin() + N * b, logits.begin() + N * (b + 1));
    relu_tanh_backward(z.data(), dw.data(), N, dz_ref.data() + N * b);
  }
  EXPECT_LE(relative_error(dz, dz_ref), 1e-5);
}

// Kernel: episym_forward.
TEST_P(EightPointKernels, EpisymResidual) {
  const auto [B, N] = GetParam();
  const auto xs = near_epipolar_points(B, N, 81);
  std::vector<float> e(std::size_t(B) * 9);
  for (std::uint32_t b = 0; b < B; ++b) {
    // E = [t]× for t ≈ (0, 0, 1) plus a small perturbation: x2ᵀ E x1 ≈ 0 for these points.
    const float m[9] = {0, -1, 0.001f * float(b), 1, 0, -0.002f, 0.0003f, 0.002f, 0};
    for (int k = 0; k < 9; ++k) e[9 * b + k] = m[k] / std::sqrt(2.0f);
  }
  rt::Buffer xs_d = device(xs), e_d = device(e), d_d = zeros(std::size_t(B) * N);
  layers::record_episym(rec(), rt::whole(xs_d), rt::whole(e_d), B, N, N, rt::whole(d_d));
  run();
  std::vector<double> ref(std::size_t(B) * N);
  const std::vector<double> xs64(xs.begin(), xs.end()), e64(e.begin(), e.end());
  for (std::uint32_t b = 0; b < B; ++b)
    episym(xs64.data() + 4 * N * b, e64.data() + 9 * b, N, ref.data() + N * b);
  EXPECT_LE(relative_error(host(d_d), ref), 1e-5);
}

// Kernels: classification_loss_forward, classification_loss_backward_logits.
TEST_P(EightPointKernels, ClassificationLoss) {
  const auto [B, N] = GetParam();
  const auto logits = random_vector<float>(std::size_t(B) * N, 91, -40.0, 40.0);  // reaches the cap
  const auto ys = random_vector<float>(std::size_t(B) * N, 92, 0.0, 3e-4);
  rt::Buffer z_d = device(logits), ys_d = device(ys), stats_d = zeros(std::size_t(B) * 8);
  rt::Buffer dz_d = device(std::vector<float>(logits.size(), 0.25f));  // added into
  const float th = 1e-4f, weight = 0.7f;
  layers::record_classification_loss(rec(), rt::whole(z_d), rt::whole(ys_d), B, N, th,
                                     rt::whole(stats_d));
  layers::record_classification_loss_backward(rec(), rt::whole(z_d), rt::whole(ys_d),
                                              rt::whole(stats_d), B, N, th, weight,
                                              rt::whole(dz_d));
  run();
  const auto stats = host(stats_d), dz = host(dz_d);
  const std::vector<double> z64(logits.begin(), logits.end()), y64(ys.begin(), ys.end());
  std::vector<double> d_ref(logits.size());
  const double loss = classification_loss(z64.data(), y64.data(), B, N, th, d_ref.data());
  double gpu_loss = 0;
  for (std::uint32_t b = 0; b < B; ++b) {
    const float* v = stats.data() + 8 * b;
    gpu_loss += 0.5 * v[0] / std::max(1.0f, v[2]) + 0.5 * v[1] / std::max(1.0f, v[3]);
  }
  EXPECT_NEAR(gpu_loss / B, loss, 1e-6 * loss);
  for (double& d : d_ref) d = 0.25 + weight * d;
  EXPECT_LE(relative_error(dz, d_ref), 1e-6);
  const PrecisionRecall pr = precision_recall(z64.data(), y64.data(), B, N, th);
  double p = 0, r = 0;
  for (std::uint32_t b = 0; b < B; ++b) {
    const float* v = stats.data() + 8 * b;
    p += v[5] > 0 ? double(v[4]) / v[5] : 0.0;
    r += v[2] > 0 ? double(v[4]) / v[2] : 0.0;
  }
  EXPECT_DOUBLE_EQ(p / B, pr.precision);
  EXPECT_DOUBLE_EQ(r / B, pr.recall);
}

// Kernels: stage_input_forward, transpose_forward.
TEST_P(EightPointKernels, StageInputAndTranspose) {
  const auto [B, N] = GetParam();
  const auto xs = random_vector<float>(std::size_t(B) * N * 4, 101);
  const auto sides = random_vector<float>(std::size_t(B) * N * 2, 102);
  const auto residual = random_vector<float>(std::size_t(B) * N, 103);
  const auto w = random_vector<float>(std::size_t(B) * N, 104);
  const std::uint32_t cin = 8;
  rt::Buffer xs_d = device(xs), s_d = device(sides), r_d = device(residual), w_d = device(w);
  rt::Buffer in_d = zeros(std::size_t(B) * cin * N), t_d = zeros(std::size_t(B) * cin * N);
  layers::record_stage_input(rec(), rt::whole(xs_d), rt::whole(s_d), 2, rt::whole(r_d),
                             rt::whole(w_d), true, map(in_d, B, cin, N));
  layers::record_transpose(rec(), map(in_d, B, cin, N), map(t_d, B, N, cin), layers::Store::kOverwrite);
  run();
  std::vector<double> ref(std::size_t(B) * cin * N), ref_t(ref.size());
  for (std::uint32_t b = 0; b < B; ++b)
    for (std::uint32_t n = 0; n < N; ++n) {
      const std::size_t p = std::size_t(b) * N + n;
      const double v[8] = {xs[4 * p], xs[4 * p + 1], xs[4 * p + 2], xs[4 * p + 3],
                           sides[2 * p], sides[2 * p + 1], residual[p], w[p]};
      for (std::uint32_t c = 0; c < cin; ++c) ref[(std::size_t(b) * cin + c) * N + n] = v[c];
    }
  reference::transpose_samples(ref_t.data(), ref.data(), reference::FeatureShape{B, cin, N});
  EXPECT_EQ(relative_error(host(in_d), ref), 0.0);
  EXPECT_EQ(relative_error(host(t_d), ref_t), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Sizes, EightPointKernels, ::testing::Values(Size{1, 37}, Size{3, 200}));

// Kernels: adam_step (in quads, with 0 and 3 elements past the last quad, at offset 0 and at an
// offset of a quad), finite_check_forward.
TEST_F(GpuLayerTest, AdamStepMatchesReference) {
  struct Case {
    std::size_t n;
    std::uint64_t skip;  // floats before each arena in its buffer
  };
  struct Arenas {
    rt::Buffer p, g, m, v;
    std::vector<float> p_ref;
    AdamState state;
  };
  AdamConfig config;
  const double t = 5;
  const std::vector<float> hyper = {float(config.lr), float(config.beta1), float(config.beta2),
                                    float(config.eps), float(1 - std::pow(config.beta1, t)),
                                    float(std::sqrt(1 - std::pow(config.beta2, t)))};
  rt::Buffer h_d = device(hyper), flag = ctx().allocate(4);
  const Case cases[] = {{1000, 0}, {1003, 0}, {1003, 4}};
  std::vector<Arenas> arenas;
  for (const Case& c : cases) {
    auto padded = [&](std::vector<float> values) {
      values.insert(values.begin(), c.skip, 0.0f);
      return device(values);
    };
    const auto p = random_vector<float>(c.n, 111), g = random_vector<float>(c.n, 112);
    const auto m = random_vector<float>(c.n, 113, -0.1, 0.1);
    const auto v = random_vector<float>(c.n, 114, 0.0, 0.01);
    Arenas a{padded(p), padded(g), padded(m), padded(v), p, AdamState{m, v, 4}};
    adam_update(config, g.data(), c.n, a.p_ref.data(), a.state);
    arenas.push_back(std::move(a));
  }
  for (std::size_t i = 0; i < arenas.size(); ++i) {
    const Arenas& a = arenas[i];
    auto arena = [&](const rt::Buffer& b) { return rt::float_range(b, cases[i].skip, cases[i].n); };
    if (i == 0) layers::record_finite_check(rec(), arena(a.g), cases[i].n, rt::whole(flag));
    layers::record_adam(rec(), arena(a.p), arena(a.g), arena(a.m), arena(a.v), rt::whole(h_d),
                        rt::whole(flag), cases[i].n);
  }
  run();
  for (std::size_t i = 0; i < arenas.size(); ++i) {
    SCOPED_TRACE("n " + std::to_string(cases[i].n) + ", offset " + std::to_string(cases[i].skip));
    auto result = [&](const rt::Buffer& b) {
      const std::vector<float> all = host(b);
      return std::vector<float>(all.begin() + cases[i].skip, all.end());
    };
    EXPECT_LE(relative_error(result(arenas[i].p), arenas[i].p_ref), 1e-6);
    EXPECT_LE(relative_error(result(arenas[i].m), arenas[i].state.m), 1e-6);
    // float32, other operation order
    EXPECT_LE(relative_error(result(arenas[i].v), arenas[i].state.v), 4e-6);
  }
}

}  // namespace
}  // namespace oanet::test
