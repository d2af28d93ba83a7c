// The pooling softmaxes (layers/diff_pool_layer.h: over the points; layers/diff_unpool_layer.h:
// over the clusters) against exact exponentials: the split e = hi + lo and the normalizer pair the
// pooling products take, and the rounded s the backward takes. Logits spread over [−30, 30] with
// some far below the maximum (e underflows), on lengths that are not multiples of the workgroup,
// in quads (lengths a multiple of 4) and in elements, through the texel and the storage modules.
//
// Tolerances (relative, per element): e = hi + lo 2e-9 (exp_of_difference: ~2⁻²⁹, where plain
// float e^(z − m) errs by up to |z − m|·2⁻²⁴ ≈ 4e-6 here); normalizer 1e-9; s 2.5e-7 (hi·(1/Σ),
// two roundings). Where the exact e is below 1e-30 only |hi + lo| ≤ 1e-30 is asked (the float
// range ends there). Without S (an eval forward), e and the normalizers are the same bits; so are
// hi and the normalizers without lo stored (the fast mode's pooling over the points).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "layers/diff_pool_layer.h"
#include "layers/diff_unpool_layer.h"
#include "tests/layers/gpu_test_support.h"

namespace oanet::test {
namespace {

struct Layout {
  std::uint32_t batch, groups, length;  // B, softmax axis and the other one (see each test)
  std::uint32_t reduce_wg = 0;          // the reduction workgroup; 0: the device's (tuning_for)
  bool storage = false;                 // the storage-buffer modules even where texels are used
};

std::vector<float> spread_logits(std::size_t n, std::uint32_t seed) {
  std::vector<float> z = random_vector<float>(n, seed, -30.0, 30.0);
  for (std::size_t i = 0; i < n; i += 7) z[i] -= 150.0f;  // far below the maximum
  return z;
}

// Checks one softmax: |index(r, j)| is element j of softmax r, |count| softmaxes of |len| each.
template <class Index>
void expect_exact(const std::vector<float>& z, const std::vector<double>& hi,
                  const std::vector<double>& lo, const std::vector<double>& s,
                  const std::vector<float>& normalizer, std::size_t count, std::size_t len,
                  Index index) {
  for (std::size_t r = 0; r < count; ++r) {
    long double m = -INFINITY, sum = 0;
    for (std::size_t j = 0; j < len; ++j) m = std::max(m, (long double)z[index(r, j)]);
    for (std::size_t j = 0; j < len; ++j) sum += std::exp((long double)z[index(r, j)] - m);
    const long double norm = (long double)normalizer[2 * r] + normalizer[2 * r + 1];
    EXPECT_LE(std::abs(norm - sum) / sum, 1e-9) << "softmax " << r;
    for (std::size_t j = 0; j < len; ++j) {
      const std::size_t i = index(r, j);
      const long double e = std::exp((long double)z[i] - m);
      const long double split = (long double)hi[i] + lo[i];
      if (e < 1e-30L) {
        EXPECT_LE(std::abs(split), 1e-30L) << "element " << i;
        continue;
      }
      EXPECT_LE(std::abs(split - e) / e, 2e-9) << "element " << i << ", z − max " << z[i] - m;
      EXPECT_LE(std::abs(s[i] - e / sum) / (e / sum), 2.5e-7) << "element " << i;
    }
  }
}

class SoftmaxKernels : public GpuLayerTest, public ::testing::WithParamInterface<Layout> {
 protected:
  // Runs |record| (a record_softmax_* function) on logits of layout |l|, then checks every one of
  // its |count| softmaxes of |len| elements, element j of softmax r at |index|(r, j).
  template <class Record, class Index>
  void check(Record record, std::size_t count, std::size_t len, Index index, std::uint32_t seed) {
    const Layout l = GetParam();
    if (l.reduce_wg != 0) tuning_.reduce_wg = l.reduce_wg;
    if (l.storage) tuning_.texels = false;
    use_precision(layers::Precision::kExact);
    const std::size_t n = std::size_t(l.batch) * l.groups * l.length;
    const std::vector<float> z = spread_logits(n, seed);
    const auto m = [&](const rt::Buffer& b) { return map(b, l.batch, l.groups, l.length); };
    rt::Buffer z_d = device(z), s_d = zeros(n), lo_d = zeros(n), norm_d = zeros(2 * count);
    const layers::FeatureMap s_map = m(s_d);
    record(rec(), m(z_d), &s_map, rt::whole(norm_d), m(lo_d));
    // An eval forward's: without S, the same e and normalizers.
    rt::Buffer z2_d = device(z), lo2_d = zeros(n), norm2_d = zeros(2 * count);
    record(rec(), m(z2_d), nullptr, rt::whole(norm2_d), m(lo2_d));
    run();
    expect_exact(z, head(host(z_d), n), head(host(lo_d), n), head(host(s_d), n), host(norm_d),
                 count, len, index);
    EXPECT_EQ(host(z2_d), host(z_d));
    EXPECT_EQ(host(lo2_d), host(lo_d));
    EXPECT_EQ(host(norm2_d), host(norm_d));
  }
};

// record_diff_pool_softmax with e's low half stored, as record_diff_unpool_softmax stores it.
void record_pool_softmax(const layers::Recorder& rec, const layers::FeatureMap& z,
                         const layers::FeatureMap* s, const rt::BufferRange& normalizer,
                         const layers::FeatureMap& e_lo) {
  layers::record_diff_pool_softmax(rec, z, s, normalizer, &e_lo);
}

// Kernels: diff_pool_softmax_forward. groups = K rows per sample, length = L points per row.
TEST_P(SoftmaxKernels, OverThePoints) {
  const Layout l = GetParam();
  check(record_pool_softmax, std::size_t(l.batch) * l.groups, l.length,
        [&](std::size_t r, std::size_t j) { return r * l.length + j; }, 3);
}

// Kernels: diff_pool_softmax_forward without e's low half (STORE_LO = 0), in a training forward
// and an eval one: hi, S and the normalizers are the bits of the run that stores lo, and the low
// half's map is not touched.
TEST_P(SoftmaxKernels, OverThePointsWithoutTheLowHalf) {
  const Layout l = GetParam();
  if (l.reduce_wg != 0) tuning_.reduce_wg = l.reduce_wg;
  if (l.storage) tuning_.texels = false;
  use_precision(layers::Precision::kFast);
  const std::size_t n = std::size_t(l.batch) * l.groups * l.length, rows = l.batch * l.groups;
  const std::vector<float> z = spread_logits(n, 5);
  const auto m = [&](const rt::Buffer& b) { return map(b, l.batch, l.groups, l.length); };
  rt::Buffer z_d = device(z), s_d = zeros(n), lo_d = zeros(n), norm_d = zeros(2 * rows);
  const layers::FeatureMap s_map = m(s_d), lo_map = m(lo_d);
  layers::record_diff_pool_softmax(rec(), m(z_d), &s_map, rt::whole(norm_d), &lo_map);
  rt::Buffer z2_d = device(z), s2_d = zeros(n), norm2_d = zeros(2 * rows);
  const layers::FeatureMap s2_map = m(s2_d);
  layers::record_diff_pool_softmax(rec(), m(z2_d), &s2_map, rt::whole(norm2_d), nullptr);
  rt::Buffer z3_d = device(z), norm3_d = zeros(2 * rows);
  layers::record_diff_pool_softmax(rec(), m(z3_d), nullptr, rt::whole(norm3_d), nullptr);
  // Where lo is not stored its binding is the recorder's placeholder, which must keep its bits.
  const std::vector<float> placeholder = host(placeholder_);
  run();
  const std::vector<float> lo = host(lo_d);
  EXPECT_TRUE(std::any_of(lo.begin(), lo.end(), [](float v) { return v != 0.0f; }))
      << "the run that stores lo wrote none";
  EXPECT_EQ(host(placeholder_), placeholder);
  EXPECT_EQ(host(z2_d), host(z_d));
  EXPECT_EQ(host(s2_d), host(s_d));
  EXPECT_EQ(host(norm2_d), host(norm_d));
  EXPECT_EQ(host(z3_d), host(z_d));
  EXPECT_EQ(host(norm3_d), host(norm_d));
}

// Kernels: diff_unpool_softmax_forward. groups = K clusters (the softmax axis), length = N points.
TEST_P(SoftmaxKernels, OverTheClusters) {
  const Layout l = GetParam();
  check(layers::record_diff_unpool_softmax, std::size_t(l.batch) * l.length, l.groups,
        [&](std::size_t c, std::size_t k) {
          const std::size_t b = c / l.length, p = c % l.length;
          return (b * l.groups + k) * l.length + p;
        },
        4);
}

INSTANTIATE_TEST_SUITE_P(Shapes, SoftmaxKernels,
                         ::testing::Values(Layout{1, 3, 37}, Layout{2, 7, 1000}, Layout{2, 500, 5},
                                           Layout{3, 9, 44}, Layout{3, 9, 44, 0, true},
                                           Layout{2, 7, 1000, 64}, Layout{1, 3, 37, 64}));

}  // namespace
}  // namespace oanet::test
