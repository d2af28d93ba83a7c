// The compensated matmul variants (matmul_compensated, _bias, _pair) and the chunked ones
// (matmul_pair, matmul_divisor) against an exact reference: every output must be the float
// nearest to the exact result, up to a small excess, where plain float32 accumulation is several
// ulp off. On odd shapes (nothing a multiple of any tile), batched, with a bias and beta
// accumulation, with B as a float pair (or a float) and a pair divisor, in every tile family.
//
// Tolerance: 0.55 ulp of each output (correct rounding is 0.5). Dot2-style accumulation rounds
// once plus an error of about (K·2⁻²⁴)²·Σ|terms|, which for these random products is < 0.01 ulp
// except for outputs that cancel to almost nothing; the division's correction step adds < 0.01
// ulp. Measured on lavapipe: 0.4998 at worst. The plain kernel on the same data is ~10³ ulp off
// (an output near zero), and must exceed 1 ulp, so the bound tells compensated from plain.
// Chunked sums (matmul_pair, and matmul_divisor of a float B) are held on positive terms, the
// pooling's regime (the exponentials are positive): a sum of at most 16 terms per chunk errs by
// about 16·2⁻²⁴ of its own size, a few hundredths of an ulp of a total over K = 2000, so 0.6 ulp;
// plain float32 accumulation over the same K drifts by several ulp and must exceed 2.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "runtime/matmul.h"
#include "tests/support/vulkan_test_context.h"
#include "tests/support/compare.h"

namespace oanet::test {
namespace {

constexpr double kUlpTolerance = 0.55;
constexpr double kChunkedUlpTolerance = 0.6;
constexpr double kChunkedTermsTolerance = 17.0;  // in 2⁻²⁴ Σ|terms|, below

// |value − exact| in units of the last place of the float nearest to |exact|.
double ulp_error(float value, long double exact) {
  const float nearest = static_cast<float>(exact);
  const float magnitude = std::abs(nearest);
  const double ulp = std::nextafter(magnitude, INFINITY) - magnitude;
  return static_cast<double>(std::abs(static_cast<long double>(value) - exact)) / ulp;
}

// How a divided product takes B: as a float pair, as a pair whose low half is zero, or as a float
// (no low half bound: matmul_divisor).
enum class LowHalf { kPair, kZero, kNone };

struct Problem {
  std::uint32_t m = 13, n = 37, k = 129, batch = 2;
  bool bias = false, beta = false, divided = false;
  LowHalf low_half = LowHalf::kPair;  // where divided
  bool positive = false;     // A and B in [1/64, 1] instead of [-1, 1]
  bool transpose_b = false;  // B stored N×K, as the pooling's assignment is
};

struct Operands {
  std::vector<float> a, b, b_lo, c0, bias, divisor;  // divisor: batch × N pairs (hi, lo)
};

Operands draw(const Problem& p, std::uint32_t seed) {
  Operands o;
  const double low = p.positive ? 1.0 / 64 : -1.0;
  o.a = random_vector<float>(std::size_t(p.batch) * p.m * p.k, seed, low, 1.0);
  o.b = random_vector<float>(std::size_t(p.batch) * p.k * p.n, seed + 1, low, 1.0);
  o.c0 = random_vector<float>(std::size_t(p.batch) * p.m * p.n, seed + 2, -1.0, 1.0);
  o.bias = random_vector<float>(p.m, seed + 3, -1.0, 1.0);
  // B's low half below half an ulp of B, the divisor's likewise: what a float pair looks like.
  const auto frac = random_vector<float>(o.b.size(), seed + 4, -0.5, 0.5);
  const float lo_scale = p.low_half == LowHalf::kPair ? 0x1p-24f : 0.0f;
  for (std::size_t i = 0; i < o.b.size(); ++i) o.b_lo.push_back(o.b[i] * frac[i] * lo_scale);
  const auto d = random_vector<float>(std::size_t(p.batch) * p.n, seed + 5, 0.5, 4.0);
  for (float v : d) {
    o.divisor.push_back(v);
    o.divisor.push_back(v * 0x1p-25f);
  }
  return o;
}

// The exact results, and the size of each one's terms: Σ|terms| (bias and beta·C included), over
// the divisor where divided.
struct Exact {
  std::vector<long double> value, terms;
};

Exact exact(const Problem& p, const Operands& o) {
  Exact out;
  out.value.resize(std::size_t(p.batch) * p.m * p.n);
  out.terms.resize(out.value.size());
  for (std::uint32_t b = 0; b < p.batch; ++b)
    for (std::uint32_t m = 0; m < p.m; ++m)
      for (std::uint32_t n = 0; n < p.n; ++n) {
        long double sum = p.bias ? o.bias[m] : 0.0L;
        long double terms = std::abs(sum);
        for (std::uint32_t k = 0; k < p.k; ++k) {
          const std::size_t bi = p.transpose_b ? (std::size_t(b) * p.n + n) * p.k + k
                                               : (std::size_t(b) * p.k + k) * p.n + n;
          const long double bv = p.divided ? (long double)o.b[bi] + o.b_lo[bi] : o.b[bi];
          const long double term = (long double)o.a[(std::size_t(b) * p.m + m) * p.k + k] * bv;
          sum += term;
          terms += std::abs(term);
        }
        const std::size_t ci = (std::size_t(b) * p.m + m) * p.n + n;
        if (p.beta) {
          sum += o.c0[ci];
          terms += std::abs((long double)o.c0[ci]);
        }
        if (p.divided) {
          const std::size_t di = 2 * (std::size_t(b) * p.n + n);
          const long double d = (long double)o.divisor[di] + o.divisor[di + 1];
          sum /= d;
          terms /= d;
        }
        out.value[ci] = sum;
        out.terms[ci] = terms;
      }
  return out;
}

// The largest errors of a result: in ulp of each output, and in units of 2⁻²⁴ of its terms' size
// (what a sum's rounding costs whatever the cancellation).
struct Errors {
  double ulp = 0, of_terms = 0;
};

// The device's result for |p| with |compensated| accumulation (chunked where |p| is divided and
// not compensated).
std::vector<float> run_product(rt::Context& ctx, const Problem& p, bool compensated,
                               const rt::MatmulConfig* config, std::uint32_t seed) {
  const Operands o = draw(p, seed);
  rt::Buffer a = ctx.allocate_array<float>(o.a.size()), b = ctx.allocate_array<float>(o.b.size());
  rt::Buffer b_lo = ctx.allocate_array<float>(o.b_lo.size());
  rt::Buffer c = ctx.allocate_array<float>(o.c0.size());
  rt::Buffer bias = ctx.allocate_array<float>(o.bias.size());
  rt::Buffer divisor = ctx.allocate_array<float>(o.divisor.size());
  ctx.upload(a, o.a);
  ctx.upload(b, o.b);
  ctx.upload(b_lo, o.b_lo);
  ctx.upload(c, o.c0);
  ctx.upload(bias, o.bias);
  ctx.upload(divisor, o.divisor);
  rt::MatmulOp op;
  op.m = p.m;
  op.n = p.n;
  op.k = p.k;
  op.batch = p.batch;
  op.batch_stride_a = p.m * p.k;
  op.batch_stride_b = p.k * p.n;
  op.transpose_b = p.transpose_b;
  op.beta = p.beta ? 1.0f : 0.0f;
  op.compensated = compensated;
  const rt::BufferRange bias_range = rt::whole(bias), b_lo_range = rt::whole(b_lo);
  const rt::BufferRange divisor_range = rt::whole(divisor);
  if (p.divided)
    op.pair = {p.low_half == LowHalf::kNone ? nullptr : &b_lo_range, &divisor_range};
  if (p.bias) op.epilogue.bias = &bias_range;
  rt::Graph g(ctx);
  rt::record_matmul(g, op, rt::whole(a), rt::whole(b), rt::whole(c), config);
  g.run();
  return ctx.download<float>(c);
}

// The errors of the device's result for |p| (run_product).
Errors run_errors(rt::Context& ctx, const Problem& p, bool compensated,
                  const rt::MatmulConfig* config, std::uint32_t seed) {
  const auto out = run_product(ctx, p, compensated, config, seed);
  const Exact ref = exact(p, draw(p, seed));
  Errors worst;
  for (std::size_t i = 0; i < ref.value.size(); ++i) {
    worst.ulp = std::max(worst.ulp, ulp_error(out[i], ref.value[i]));
    const long double error = std::abs(static_cast<long double>(out[i]) - ref.value[i]);
    worst.of_terms = std::max(worst.of_terms, static_cast<double>(error / (ref.terms[i] * 0x1p-24L)));
  }
  return worst;
}

const rt::MatmulConfig kRegisterBlocked{8, 8, 8, 8, 0};
const rt::MatmulConfig kSharedTiled{16, 16, 4, 4, 16};
const rt::MatmulConfig kOddTiles{8, 4, 3, 5, 7};
const rt::MatmulConfig kRegistersUnshared{6, 2, 4, 4, 0};  // A not shared across a subgroup
const rt::MatmulConfig kRegistersWide{8, 1, 32, 16, 0};    // capped to 8x8 per invocation
const rt::MatmulConfig kRegistersWideTexels{8, 1, 32, 16, 0, true};  // operands as texel buffers
const rt::MatmulConfig kOddTilesTexels{8, 4, 3, 5, 7, true};

class CompensatedMatmul : public VulkanTest,
                          public ::testing::WithParamInterface<const rt::MatmulConfig*> {};

// Kernels: matmul_compensated, matmul (the uncompensated contrast).
TEST_P(CompensatedMatmul, RoundsOnce) {
  const Problem p;
  EXPECT_LE(run_errors(ctx(), p, true, GetParam(), 1).ulp, kUlpTolerance);
  EXPECT_GT(run_errors(ctx(), p, false, GetParam(), 1).ulp, 1.0)
      << "plain float32 accumulation is this accurate: the data no longer tests compensation";
}

// Kernels: matmul_compensated_bias (a conv forward with a residual added in place).
TEST_P(CompensatedMatmul, BiasAndResidualJoinTheSum) {
  Problem p;
  p.bias = p.beta = true;
  EXPECT_LE(run_errors(ctx(), p, true, GetParam(), 2).ulp, kUlpTolerance);
}

// Kernels: matmul_compensated_pair (the pooling products).
TEST_P(CompensatedMatmul, PairOperandAndPairDivisor) {
  Problem p;
  p.divided = true;
  p.k = 200;
  EXPECT_LE(run_errors(ctx(), p, true, GetParam(), 3).ulp, kUlpTolerance);
}

// Kernels: matmul_pair (the pooling products of the fast kernels), matmul (the plain contrast).
TEST_P(CompensatedMatmul, ChunkedPairProductOfPositiveTerms) {
  Problem p;
  p.divided = p.positive = true;
  p.k = 2000;
  EXPECT_LE(run_errors(ctx(), p, false, GetParam(), 4).ulp, kChunkedUlpTolerance);
  p.divided = false;
  EXPECT_GT(run_errors(ctx(), p, false, GetParam(), 4).ulp, 2.0)
      << "plain float32 accumulation is this accurate: the data no longer tests chunking";
}

// Kernels: matmul_pair on mixed signs, in the shapes of the pooling products: DiffPool's x·Eᵀ
// (B transposed, a sum over N = 83 points) and DiffUnpool's x·E (a sum over K = 9 clusters). A
// chunk of c terms rounds by at most about c·2⁻²⁴ of its terms' size and the result once more, so
// with c ≤ 16 every output is within 17·2⁻²⁴ Σ|terms| / d (measured 2.2); a misplaced operand or
// divisor is off by the size of the result itself, 2²⁴ times more.
TEST_P(CompensatedMatmul, ChunkedPairProductWithinItsTermsOnPoolingShapes) {
  Problem pool;
  pool.divided = pool.transpose_b = true;
  pool.m = 16;
  pool.n = 9;
  pool.k = 83;
  EXPECT_LE(run_errors(ctx(), pool, false, GetParam(), 5).of_terms, kChunkedTermsTolerance);
  Problem unpool;
  unpool.divided = true;
  unpool.m = 16;
  unpool.n = 83;
  unpool.k = 9;
  EXPECT_LE(run_errors(ctx(), unpool, false, GetParam(), 6).of_terms, kChunkedTermsTolerance);
}

// Kernels: matmul_divisor (a float B: the fast mode's DiffPool product) against matmul_pair with a
// zero low half, bit for bit (the same chunks, sums and division), and within its terms on the
// pooling shapes like the pair product above, on K = 2000 positive terms within 0.6 ulp.
TEST_P(CompensatedMatmul, ChunkedQuotientOfAFloatOperand) {
  for (const bool transpose_b : {true, false}) {
    Problem p;
    p.divided = true;
    p.transpose_b = transpose_b;
    p.m = 16;
    p.n = transpose_b ? 9 : 83;
    p.k = transpose_b ? 83 : 9;
    p.low_half = LowHalf::kZero;
    const std::vector<float> zero_low_half = run_product(ctx(), p, false, GetParam(), 7);
    p.low_half = LowHalf::kNone;
    EXPECT_EQ(run_product(ctx(), p, false, GetParam(), 7), zero_low_half);
    EXPECT_LE(run_errors(ctx(), p, false, GetParam(), 8).of_terms, kChunkedTermsTolerance);
  }
  Problem positive;
  positive.divided = positive.positive = true;
  positive.low_half = LowHalf::kNone;
  positive.k = 2000;
  EXPECT_LE(run_errors(ctx(), positive, false, GetParam(), 9).ulp, kChunkedUlpTolerance);
}

INSTANTIATE_TEST_SUITE_P(Tiles, CompensatedMatmul,
                         ::testing::Values(&kRegisterBlocked, &kSharedTiled, &kOddTiles,
                                           &kRegistersUnshared, &kRegistersWide,
                                           &kRegistersWideTexels, &kOddTilesTexels));

}  // namespace
}  // namespace oanet::test
