// The [InstanceNorm →] BatchNorm → ReLU chain on the GPU (layers/norm_ops) against the CPU
// reference's instance_norm / batch_norm / relu, forward in training and eval mode (with the
// running-statistics update) and backward, on shapes that are not multiples of the workgroup size.
//
// Tolerances: the forward output within 1 ulp of the CPU reference's float path (pair
// statistics and pair arithmetic, every result rounded once where the reference rounds), and
// relative to the double path (max|gpu − ref| / max|ref|) 1e-6: the InstanceNorm output rounded
// to float (2⁻²⁴) times the BatchNorm's gain. Running statistics 2e-5 (updated from the float
// statistics). Backward 1e-4 (float statistics, three nested mean subtractions cancel about one
// more decimal digit than the forward's 2e-5 of float32 statistics).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <span>

#include "host/reference/batch_norm.h"
#include "host/reference/instance_norm.h"
#include "host/reference/pointwise.h"
#include "layers/norm_ops.h"
#include "layers/rank_sync_ops.h"
#include "tests/layers/gpu_test_support.h"

namespace oanet::test {
namespace {

constexpr double kForwardTolerance = 1e-6;
constexpr double kUlp = 1.0 / (1 << 24);  // float's relative spacing at 1

using reference::FeatureShape;

struct Shape {
  std::uint32_t batch, channels, length;
  bool instance_norm;
  std::uint32_t reduce_wg = 0;  // the reduction workgroup; 0: the device's (tuning_for)
  bool storage = false;         // the storage-buffer modules even where the device's are texels
};

struct ReferenceChain;

class NormKernels : public GpuLayerTest, public ::testing::WithParamInterface<Shape> {
 protected:
  void SetUp() override {
    GpuLayerTest::SetUp();
    if (GetParam().reduce_wg != 0) tuning_.reduce_wg = GetParam().reduce_wg;
    if (GetParam().storage) tuning_.texels = false;
  }
  // The fast mode's statistics of x (instance_norm_moments_forward, norm_affine_forward) against
  // double ones of the same float input and the double chain |ref| (whose running statistics
  // became |rm|, |rv|): the InstanceNorm mean within 2 ulps and the variance within 4 (float
  // statistics from compensated two-pass sums, max|Δ| / max|ref|), the affine map applied within
  // 1e-5 of the chain (float statistics, as in the rank-synced test below), the running
  // statistics within 2e-5.
  void expect_fast_statistics(const std::vector<double>& x, const std::vector<double>& gamma,
                              const std::vector<double>& beta, const std::vector<double>& rm0,
                              const std::vector<double>& rv0, const ReferenceChain& ref,
                              const std::vector<double>& rm, const std::vector<double>& rv,
                              bool training);
};

// A chain's operands for shape |s| from seeds |seed|, |seed| + 1, …: the input offset and scaled
// so the statistics are not trivially 0 and 1, γ, β, the running statistics and the output
// gradient.
struct ChainOperands {
  std::vector<double> x, gamma, beta, running_mean, running_var, dy;
};

ChainOperands draw_chain(const FeatureShape& s, std::uint32_t seed) {
  return {random_vector<double>(s.size(), seed, -3.0, 5.0),
          random_vector<double>(s.channels, seed + 1, 0.5, 1.5),
          random_vector<double>(s.channels, seed + 2, -0.5, 0.5),
          random_vector<double>(s.channels, seed + 3, -0.2, 0.2),
          random_vector<double>(s.channels, seed + 4, 0.5, 2.0),
          random_vector<double>(s.size(), seed + 5)};
}

struct ReferenceChain {
  std::vector<double> normalized, in_rstd, xhat, bn_rstd, out;
};

ReferenceChain reference_forward(const std::vector<double>& x, const FeatureShape& s,
                                 bool instance_norm, const std::vector<double>& gamma,
                                 const std::vector<double>& beta, std::vector<double>& rm,
                                 std::vector<double>& rv, bool training) {
  ReferenceChain r;
  r.normalized = x;
  if (instance_norm) {
    r.in_rstd.resize(s.batch * s.channels);
    reference::instance_norm_forward(r.normalized.data(), r.in_rstd.data(), x.data(), s);
  }
  r.xhat.resize(s.size());
  r.bn_rstd.resize(s.channels);
  r.out.resize(s.size());
  reference::BatchNormTensors<double> bn{gamma.data(), beta.data(), rm.data(), rv.data()};
  reference::batch_norm_forward(r.out.data(), r.xhat.data(), r.bn_rstd.data(),
                                r.normalized.data(), bn, s, training);
  reference::relu_forward(r.out.data(), r.out.data(), s.size());
  return r;
}

// The chain in the CPU reference's float path, from the same float inputs.
std::vector<float> float_reference_forward(const std::vector<double>& x, const FeatureShape& s,
                                           bool instance_norm, const std::vector<double>& gamma,
                                           const std::vector<double>& beta,
                                           std::vector<float>& rm, std::vector<float>& rv,
                                           bool training) {
  std::vector<float> in(x.begin(), x.end()), normalized = in, rstd(s.batch * s.channels);
  if (instance_norm) reference::instance_norm_forward(normalized.data(), rstd.data(), in.data(), s);
  const std::vector<float> g(gamma.begin(), gamma.end()), b(beta.begin(), beta.end());
  std::vector<float> xhat(s.size()), bn_rstd(s.channels), out(s.size());
  reference::BatchNormTensors<float> bn{g.data(), b.data(), rm.data(), rv.data()};
  reference::batch_norm_forward(out.data(), xhat.data(), bn_rstd.data(), normalized.data(), bn, s,
                                training);
  reference::relu_forward(out.data(), out.data(), s.size());
  return out;
}

// The largest distance in units in the last place between corresponding floats.
std::int64_t max_ulp_distance(const std::vector<float>& a, const std::vector<float>& b) {
  const auto ordered = [](float v) {  // floats as integers in their numeric order
    std::int32_t i;
    std::memcpy(&i, &v, sizeof i);
    return i < 0 ? std::int64_t(std::numeric_limits<std::int32_t>::min()) - i : std::int64_t(i);
  };
  std::int64_t worst = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
    worst = std::max(worst, std::abs(ordered(a[i]) - ordered(b[i])));
  return worst;
}

// y = relu(a·x + s) per (b, channel) from the fast mode's affine map (2×B×C: a, then s), as the
// convolutions that take it apply it to their operand.
std::vector<double> affine_applied(const std::vector<double>& x, const std::vector<float>& affine,
                                   const FeatureShape& s) {
  std::vector<double> y(s.size());
  const std::size_t rows = std::size_t(s.batch) * s.channels, len = std::size_t(s.points);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t l = 0; l < len; ++l) {
      const float v = std::fma(affine[r], float(x[r * len + l]), affine[rows + r]);
      y[r * len + l] = std::max(v, 0.0f);
    }
  return y;
}

// The mean and biased variance of each of the |rows| rows of |length| values of |x| rounded to
// float, two passes in double: what the fast mode's float statistics are held to.
struct RowMoments {
  std::vector<double> mean, var;
};
RowMoments double_row_moments(const std::vector<double>& x, std::size_t rows, std::size_t length) {
  RowMoments m;
  for (std::size_t r = 0; r < rows; ++r) {
    const auto row = std::span(x).subspan(r * length, length);
    double sum = 0.0, squares = 0.0;
    for (double v : row) sum += float(v);
    const double mean = sum / double(length);
    for (double v : row) squares += (float(v) - mean) * (float(v) - mean);
    m.mean.push_back(mean);
    m.var.push_back(squares / double(length));
  }
  return m;
}

void NormKernels::expect_fast_statistics(
    const std::vector<double>& x, const std::vector<double>& gamma, const std::vector<double>& beta,
    const std::vector<double>& rm0, const std::vector<double>& rv0, const ReferenceChain& ref,
    const std::vector<double>& rm, const std::vector<double>& rv, bool training) {
  SCOPED_TRACE("fast statistics");
  const Shape sh = GetParam();
  const FeatureShape s{sh.batch, sh.channels, sh.length};
  const std::size_t rows = std::size_t(sh.batch) * sh.channels;
  const RowMoments expected = double_row_moments(x, rows, sh.length);
  rt::Buffer x_d = device(x), g_d = device(gamma), b_d = device(beta);
  rt::Buffer rm_d = device(rm0), rv_d = device(rv0);
  const layers::Norms norms =
      sh.instance_norm ? layers::Norms::kInstanceAndBatch : layers::Norms::kBatch;
  const layers::NormChain chain{
      norms, {rt::whole(g_d), rt::whole(b_d), {}, {}, rt::whole(rm_d), rt::whole(rv_d)}};
  layers::NormStats stats = layers::allocate_norm_stats(ctx(), sh.batch, sh.channels, norms);
  use_precision(layers::Precision::kFast);
  layers::record_norm_affine(rec(), chain, map(x_d, sh.batch, sh.channels, sh.length), stats,
                             training);
  run();
  if (sh.instance_norm) {
    EXPECT_LE(relative_error(head(host(stats.in_mean), rows), expected.mean), 2 * kUlp);
    EXPECT_LE(relative_error(head(host(stats.in_var), rows), expected.var), 4 * kUlp);
  }
  EXPECT_LE(relative_error(affine_applied(x, host(stats.affine), s), ref.out), 1e-5);
  EXPECT_LE(relative_error(host(rm_d), rm), 2e-5);
  EXPECT_LE(relative_error(host(rv_d), rv), 2e-5);
}

// Kernels: channel_stats_forward, norm_relu_forward, norm_relu_backward_input,
// norm_relu_backward_params.
TEST_P(NormKernels, ForwardBackwardMatchReference) {
  const Shape sh = GetParam();
  const FeatureShape s{sh.batch, sh.channels, sh.length};
  const auto& [x, gamma, beta, rm0, rv0, dy] = draw_chain(s, 11);

  for (bool training : {false, true}) {
    SCOPED_TRACE(training ? "training" : "eval");
    std::vector<double> rm = rm0, rv = rv0;
    const ReferenceChain ref =
        reference_forward(x, s, sh.instance_norm, gamma, beta, rm, rv, training);

    rt::Buffer x_d = device(x), g_d = device(gamma), b_d = device(beta);
    rt::Buffer rm_d = device(rm0), rv_d = device(rv0), y_d = zeros(s.size());
    rt::Buffer dg_d = zeros(sh.channels), db_d = zeros(sh.channels);
    rt::Buffer dy_d = device(dy), dx_d = zeros(s.size());
    const layers::Norms norms =
        sh.instance_norm ? layers::Norms::kInstanceAndBatch : layers::Norms::kBatch;
    layers::NormChain chain{norms,
                            {rt::whole(g_d), rt::whole(b_d), rt::whole(dg_d), rt::whole(db_d),
                             rt::whole(rm_d), rt::whole(rv_d)}};
    layers::NormStats stats =
        layers::allocate_norm_stats(ctx(), sh.batch, sh.channels, norms);
    const auto xm = map(x_d, sh.batch, sh.channels, sh.length);
    rt::Graph g(ctx());
    layers::Recorder r(g, tuning_, placeholder_, layers::Precision::kExact);
    layers::record_norm_relu_forward(r, chain, xm, stats, training,
                                     map(y_d, sh.batch, sh.channels, sh.length));
    if (training) {
      layers::record_norm_relu_backward(r, chain, xm, stats,
                                        map(dy_d, sh.batch, sh.channels, sh.length),
                                        map(dx_d, sh.batch, sh.channels, sh.length), layers::Store::kOverwrite);
    }
    g.run();
    const std::vector<float> y = host(y_d);
    EXPECT_LE(relative_error(y, ref.out), kForwardTolerance);
    // The CPU reference in float rounds t and y once each, as the kernels do from their pair
    // statistics: the same floats, up to a last-place tie.
    std::vector<float> rm_f(rm0.begin(), rm0.end()), rv_f(rv0.begin(), rv0.end());
    const std::vector<float> y_cpu = float_reference_forward(x, s, sh.instance_norm, gamma, beta,
                                                             rm_f, rv_f, training);
    EXPECT_LE(max_ulp_distance(y, y_cpu), 1);
    EXPECT_LE(relative_error(host(rm_d), rm), 2e-5);
    EXPECT_LE(relative_error(host(rv_d), rv), 2e-5);
    expect_fast_statistics(x, gamma, beta, rm0, rv0, ref, rm, rv, training);
    if (!training) continue;

    std::vector<double> d = dy, dgamma(sh.channels, 0.0), dbeta(sh.channels, 0.0);
    reference::relu_backward(d.data(), d.data(), ref.out.data(), s.size());
    reference::batch_norm_backward(d.data(), dgamma.data(), dbeta.data(), d.data(),
                                   ref.xhat.data(), ref.bn_rstd.data(), gamma.data(), s, true);
    if (sh.instance_norm) {
      reference::instance_norm_backward(d.data(), d.data(), ref.normalized.data(),
                                        ref.in_rstd.data(), s);
    }
    EXPECT_LE(relative_error(host(dg_d), dgamma), 1e-4);
    EXPECT_LE(relative_error(host(db_d), dbeta), 1e-4);
    EXPECT_LE(relative_error(host(dx_d), d), 1e-4);
  }
}

// R ranks that all hold this rank's shard: the global batch is R copies of it, so the CPU
// reference on that batch is what the synchronized chain must compute, including the running
// update with the global count. The collectives of real ranks run under mpirun in
// tests/parallel; this communicator gives every rank's values as the ordered exchange does.
class ReplicatedRanks final : public parallel::Communicator {
 public:
  explicit ReplicatedRanks(int ranks) : ranks_(ranks) {}
  int rank() const override { return 0; }
  int size() const override { return ranks_; }
  std::vector<double> allgather(std::span<const double> mine, std::string_view) override {
    std::vector<double> all;
    for (int r = 0; r < ranks_; ++r) all.insert(all.end(), mine.begin(), mine.end());
    return all;
  }
  void sum(std::span<float> values, double scale, std::string_view) override {
    for (float& v : values) v = static_cast<float>(scale * ranks_ * double(v));
  }
  parallel::CollectiveStats stats() const override { return {}; }

 private:
  int ranks_;
};

template <class T>
std::vector<T> repeated(const std::vector<T>& v, int times) {
  std::vector<T> out;
  for (int i = 0; i < times; ++i) out.insert(out.end(), v.begin(), v.end());
  return out;
}

// Kernels of data-parallel training (docs/parallel.md): the statistics kernels without their
// running update (channel_stats_forward, norm_affine_forward with RANK_SYNC), the exchanges of
// layers/rank_sync_ops, batch_norm_rank_finish (with and without the affine map), and the
// backward with dγ, dβ averaged over the ranks; against the CPU reference on the global batch, in
// both precision modes. Tolerances: exact as above; fast 1e-5 forward (float statistics).
// dγ, dβ on a rank are the global sums divided by R (each rank works in its own shard's units);
// dx is the global batch's.
TEST_P(NormKernels, RankSyncedChainIsTheChainOfTheGlobalBatch) {
  constexpr int kRanks = 2;
  const Shape sh = GetParam();
  const FeatureShape s{sh.batch, sh.channels, sh.length};
  const FeatureShape global{sh.batch * kRanks, sh.channels, sh.length};
  const auto& [x, gamma, beta, rm0, rv0, dy] = draw_chain(s, 31);

  std::vector<double> rm = rm0, rv = rv0;
  const std::vector<double> xg = repeated(x, kRanks);
  const ReferenceChain ref = reference_forward(xg, global, sh.instance_norm, gamma, beta, rm, rv,
                                               /*training=*/true);
  std::vector<double> d = repeated(dy, kRanks), dgamma(sh.channels, 0.0), dbeta(sh.channels, 0.0);
  reference::relu_backward(d.data(), d.data(), ref.out.data(), global.size());
  reference::batch_norm_backward(d.data(), dgamma.data(), dbeta.data(), d.data(), ref.xhat.data(),
                                 ref.bn_rstd.data(), gamma.data(), global, true);
  if (sh.instance_norm)
    reference::instance_norm_backward(d.data(), d.data(), ref.normalized.data(),
                                      ref.in_rstd.data(), global);
  for (double& v : dgamma) v /= kRanks;
  for (double& v : dbeta) v /= kRanks;

  for (layers::Precision precision : {layers::Precision::kExact, layers::Precision::kFast}) {
    SCOPED_TRACE(layers::precision_name(precision));
    rt::Buffer x_d = device(x), g_d = device(gamma), b_d = device(beta);
    rt::Buffer rm_d = device(rm0), rv_d = device(rv0), y_d = zeros(s.size());
    rt::Buffer dg_d = zeros(sh.channels), db_d = zeros(sh.channels);
    rt::Buffer dy_d = device(dy), dx_d = zeros(s.size());
    rt::Buffer staging = ctx().allocate(layers::rank_staging_floats(0, sh.channels) * sizeof(float),
                                        rt::BufferUsage::HostShared);
    const layers::Norms norms =
        sh.instance_norm ? layers::Norms::kInstanceAndBatch : layers::Norms::kBatch;
    layers::NormChain chain{norms,
                            {rt::whole(g_d), rt::whole(b_d), rt::whole(dg_d), rt::whole(db_d),
                             rt::whole(rm_d), rt::whole(rv_d)}};
    layers::NormStats stats = layers::allocate_norm_stats(ctx(), sh.batch, sh.channels, norms);
    ReplicatedRanks ranks(kRanks);
    rt::Graph g(ctx());
    const layers::Recorder r(g, tuning_, placeholder_, precision, nullptr, {&ranks, &staging});
    ASSERT_TRUE(r.synced());
    const auto xm = map(x_d, sh.batch, sh.channels, sh.length);
    const bool fast = precision == layers::Precision::kFast;
    if (fast) {  // the statistics as the affine map the convolutions apply
      layers::record_norm_affine(r, chain, xm, stats, true);
    } else {
      layers::record_norm_relu_forward(r, chain, xm, stats, true,
                                       map(y_d, sh.batch, sh.channels, sh.length));
    }
    layers::record_norm_relu_backward(r, chain, xm, stats,
                                      map(dy_d, sh.batch, sh.channels, sh.length),
                                      map(dx_d, sh.batch, sh.channels, sh.length),
                                      layers::Store::kOverwrite);
    g.run();
    const double forward = precision == layers::Precision::kExact ? kForwardTolerance : 1e-5;
    const auto shard = [&](const std::vector<double>& v) {  // this rank's copy: the first
      return std::vector<double>(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(s.size()));
    };
    const double y_error =
        fast ? relative_error(affine_applied(x, host(stats.affine), s), shard(ref.out))
             : relative_error(host(y_d), shard(ref.out));
    EXPECT_LE(y_error, forward);
    EXPECT_LE(relative_error(host(rm_d), rm), 2e-5);
    EXPECT_LE(relative_error(host(rv_d), rv), 2e-5);
    EXPECT_LE(relative_error(host(dg_d), dgamma), 1e-4);
    EXPECT_LE(relative_error(host(db_d), dbeta), 1e-4);
    EXPECT_LE(relative_error(host(dx_d), shard(d)), 1e-4);
  }
}

// The InstanceNorm statistics, and an eval forward's affine map, are the same floats whether
// norm_affine_forward computes them (a batch of 1) or instance_norm_moments_forward does (a larger
// batch: the statistics, and in eval the affine map too): each sample of a batch of 2 against that
// sample alone (sample 1 where its rows start on a quad), rows that are and are not quads, storage
// and texel modules.
TEST_F(GpuLayerTest, InstanceNormStatisticsAreTheSameFloatsFromEitherKernel) {
  const std::uint32_t C = 5;
  for (const bool texels : {false, true})
    for (const std::uint32_t L : {37u, 44u}) {
      SCOPED_TRACE(detail::concat("L ", L, texels ? ", texels" : ", storage"));
      tuning_.texels = texels;
      rt::Buffer x_d = device(random_vector<double>(2 * C * L, 61, -2.0, 3.0));
      rt::Buffer g_d = device(random_vector<double>(C, 62, 0.5, 1.5));
      rt::Buffer b_d = device(random_vector<double>(C, 63, -0.5, 0.5));
      rt::Buffer rm_d = device(random_vector<double>(C, 64, -0.2, 0.2));
      rt::Buffer rv_d = device(random_vector<double>(C, 65, 0.5, 2.0));
      const layers::NormChain chain{
          layers::Norms::kInstanceAndBatch,
          {rt::whole(g_d), rt::whole(b_d), {}, {}, rt::whole(rm_d), rt::whole(rv_d)}};
      // Per sample: the mean, variance, a and s of its C rows.
      struct Rows {
        std::vector<float> mean, var, a, s;
      };
      const auto rows_of = [&](const layers::NormStats& stats, std::uint32_t batch,
                               std::uint32_t b) {
        const auto part = [&](const rt::Buffer& buffer, std::uint32_t first) {
          const std::vector<float> v = host(buffer);
          return std::vector<float>(v.begin() + first, v.begin() + first + C);
        };
        return Rows{part(stats.in_mean, b * C), part(stats.in_var, b * C),
                    part(stats.affine, b * C), part(stats.affine, (batch + b) * C)};
      };
      const bool sample1 = L % 4 == 0;
      const auto run_batch = [&](std::uint32_t batch, std::uint32_t first_sample) {
        use_precision(layers::Precision::kFast);
        layers::NormStats stats =
            layers::allocate_norm_stats(ctx(), batch, C, layers::Norms::kInstanceAndBatch);
        const layers::FeatureMap x{rt::float_range(x_d, first_sample * C * L, batch * C * L),
                                   batch, C, L};
        layers::record_norm_affine(rec(), chain, x, stats, /*training=*/false);
        run();
        std::vector<Rows> samples;
        for (std::uint32_t b = 0; b < batch; ++b) samples.push_back(rows_of(stats, batch, b));
        return samples;
      };
      const std::vector<Rows> pair = run_batch(2, 0);
      for (std::uint32_t b = 0; b < (sample1 ? 2u : 1u); ++b) {
        SCOPED_TRACE(detail::concat("sample ", b));
        const Rows alone = run_batch(1, b)[0];
        EXPECT_EQ(pair[b].mean, alone.mean);
        EXPECT_EQ(pair[b].var, alone.var);
        EXPECT_EQ(pair[b].a, alone.a);
        EXPECT_EQ(pair[b].s, alone.s);
      }
    }
}

// More (b, g) rows than the device's workgroup count: norm_affine_forward's own loop over the
// samples computes the InstanceNorm statistics, within 2 ulps of the mean and 4 of the variance
// of double statistics (as ForwardBackwardMatchReference holds them).
TEST_F(GpuLayerTest, InstanceNormStatisticsPastTheGroupCountLimit) {
  const std::uint32_t limit = ctx().device().max_workgroup_count[0];
  if (limit > (1u << 20))
    GTEST_SKIP() << "a group-count limit of " << limit << " needs too big a map";
  const std::uint32_t B = 2, C = limit / 2 + 1, L = 4;
  const std::vector<double> x = random_vector<double>(std::size_t(B) * C * L, 71, -2.0, 3.0);
  const std::size_t rows = std::size_t(B) * C;
  const RowMoments expected = double_row_moments(x, rows, L);
  rt::Buffer x_d = device(x), g_d = device(std::vector<float>(C, 1.0f)), b_d = zeros(C);
  rt::Buffer rm_d = zeros(C), rv_d = device(std::vector<float>(C, 1.0f));
  const layers::NormChain chain{
      layers::Norms::kInstanceAndBatch,
      {rt::whole(g_d), rt::whole(b_d), {}, {}, rt::whole(rm_d), rt::whole(rv_d)}};
  layers::NormStats stats =
      layers::allocate_norm_stats(ctx(), B, C, layers::Norms::kInstanceAndBatch);
  use_precision(layers::Precision::kFast);
  layers::record_norm_affine(rec(), chain, map(x_d, B, C, L), stats, /*training=*/false);
  run();
  EXPECT_LE(relative_error(head(host(stats.in_mean), rows), expected.mean), 2 * kUlp);
  EXPECT_LE(relative_error(head(host(stats.in_var), rows), expected.var), 4 * kUlp);
}

INSTANTIATE_TEST_SUITE_P(Shapes, NormKernels,
                         ::testing::Values(Shape{1, 8, 37, true}, Shape{2, 13, 200, true},
                                           Shape{2, 16, 5, true}, Shape{2, 11, 24, false},
                                           Shape{1, 5, 129, false}, Shape{2, 13, 200, true, 64},
                                           Shape{1, 5, 129, false, 64},
                                           Shape{2, 13, 200, true, 0, true},
                                           Shape{2, 16, 5, true, 0, true}));

// The input-gradient kernel adds into dx when asked (a block input that also feeds a shortcut),
// and adds a residual map (a block's identity-path gradient), on rows that are and are not quads,
// through the storage and the texel module.
TEST_F(GpuLayerTest, NormBackwardAccumulatesAndAddsTheResidual) {
  const std::uint32_t B = 2, C = 3;
  for (const bool texels : {false, true})
    for (const std::uint32_t L : {41u, 44u}) {
      SCOPED_TRACE(detail::concat("L ", L, texels ? ", texels" : ", storage"));
      tuning_.texels = texels;
      use_precision(layers::Precision::kExact);
      const auto x = random_vector<double>(B * C * L, 21);
      const auto dy = random_vector<double>(B * C * L, 22);
      const auto base = random_vector<double>(B * C * L, 23);
      rt::Buffer x_d = device(x), dy_d = device(dy), g_d = device(std::vector<float>(C, 1.0f));
      rt::Buffer b_d = device(std::vector<float>(C, 0.1f)), rm = zeros(C), rv = zeros(C);
      rt::Buffer dg = zeros(C), db = zeros(C), dx1 = zeros(B * C * L), dx2 = device(base);
      rt::Buffer dx3 = zeros(B * C * L), residual = device(base), y = zeros(B * C * L);
      layers::NormChain chain{layers::Norms::kInstanceAndBatch,
                              {rt::whole(g_d), rt::whole(b_d), rt::whole(dg), rt::whole(db),
                               rt::whole(rm), rt::whole(rv)}};
      layers::NormStats stats =
          layers::allocate_norm_stats(ctx(), B, C, layers::Norms::kInstanceAndBatch);
      const auto m = [&](const rt::Buffer& buffer) { return map(buffer, B, C, L); };
      layers::record_norm_relu_forward(rec(), chain, m(x_d), stats, true, m(y));
      layers::record_norm_relu_backward(rec(), chain, m(x_d), stats, m(dy_d), m(dx1),
                                        layers::Store::kOverwrite);
      layers::record_norm_relu_backward(rec(), chain, m(x_d), stats, m(dy_d), m(dx2),
                                        layers::Store::kAdd);
      const layers::FeatureMap r = m(residual);
      layers::record_norm_relu_backward(rec(), chain, m(x_d), stats, m(dy_d), m(dx3),
                                        layers::Store::kOverwrite, &r);
      run();
      const auto a = host(dx1);
      std::vector<double> expected(a.size());
      for (std::size_t i = 0; i < a.size(); ++i) expected[i] = double(a[i]) + float(base[i]);
      EXPECT_LE(relative_error(host(dx2), expected), 1e-6);
      EXPECT_LE(relative_error(host(dx3), expected), 1e-6);
    }
}

}  // namespace
}  // namespace oanet::test
