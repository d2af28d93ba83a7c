// The BLAS entry of the fast CPU network (host/cpu/blas.h) against a plain triple loop in long
// double, on shapes that are not multiples of any kernel's tile, with every transpose, row
// strides longer than the rows, and beta 0 and 1; and its thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <tuple>
#include <utility>

#include "base/error.h"
#include "host/cpu/blas.h"
#include "tests/support/compare.h"

namespace oanet::cpu {
namespace {

// C = op(A)·op(B) + beta·C in long double, row-major with the given strides.
template <class T>
std::vector<double> naive(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k,
                          const std::vector<T>& a, std::int64_t lda, const std::vector<T>& b,
                          std::int64_t ldb, double beta, const std::vector<T>& c,
                          std::int64_t ldc) {
  std::vector<double> out(c.begin(), c.end());
  for (std::int64_t i = 0; i < m; ++i)
    for (std::int64_t j = 0; j < n; ++j) {
      long double sum = 0;
      for (std::int64_t l = 0; l < k; ++l) {
        const T x = op_a == Op::kNone ? a[i * lda + l] : a[l * lda + i];
        const T y = op_b == Op::kNone ? b[l * ldb + j] : b[j * ldb + l];
        sum += static_cast<long double>(x) * y;
      }
      out[i * ldc + j] = static_cast<double>(sum + beta * c[i * ldc + j]);
    }
  return out;
}

template <class T>
void expect_gemm_matches(Op op_a, Op op_b, double beta, double tolerance) {
  const std::int64_t m = 37, n = 53, k = 29, pad = 3;  // none a multiple of 4, 8 or 16
  const std::int64_t lda = (op_a == Op::kNone ? k : m) + pad;
  const std::int64_t ldb = (op_b == Op::kNone ? n : k) + pad, ldc = n + pad;
  const auto a = test::random_vector<T>((op_a == Op::kNone ? m : k) * lda, 1);
  const auto b = test::random_vector<T>((op_b == Op::kNone ? k : n) * ldb, 2);
  auto c = test::random_vector<T>(m * ldc, 3);
  const std::vector<double> expected = naive(op_a, op_b, m, n, k, a, lda, b, ldb, beta, c, ldc);
  gemm(op_a, op_b, m, n, k, T(1), a.data(), lda, b.data(), ldb, T(beta), c.data(), ldc);
  EXPECT_LT(test::relative_error(c, expected), tolerance);
  // The padding of each row of C is left as it was.
  const auto untouched = test::random_vector<T>(m * ldc, 3);
  for (std::int64_t i = 0; i < m; ++i)
    for (std::int64_t j = n; j < ldc; ++j) EXPECT_EQ(c[i * ldc + j], untouched[i * ldc + j]);
}

class Gemm : public ::testing::TestWithParam<std::tuple<Op, Op, double>> {};

// Relative errors: float ~1e-7 per product and ~√k of them; double ~1e-16.
TEST_P(Gemm, FloatMatchesTheTripleLoop) {
  const auto [op_a, op_b, beta] = GetParam();
  expect_gemm_matches<float>(op_a, op_b, beta, 2e-6);
}

TEST_P(Gemm, DoubleMatchesTheTripleLoop) {
  const auto [op_a, op_b, beta] = GetParam();
  expect_gemm_matches<double>(op_a, op_b, beta, 1e-14);
}

INSTANTIATE_TEST_SUITE_P(EveryTranspose, Gemm,
                         ::testing::Combine(::testing::Values(Op::kNone, Op::kTranspose),
                                            ::testing::Values(Op::kNone, Op::kTranspose),
                                            ::testing::Values(0.0, 1.0)));

TEST(Gemm, StridesShorterThanTheRowsAreAnError) {
  std::vector<float> a(12), b(12), c(12);
  EXPECT_THROW(gemm(Op::kNone, Op::kNone, 3, 4, 3, 1.f, a.data(), 2, b.data(), 4, 0.f, c.data(), 4),
               Error);
  EXPECT_THROW(gemm(Op::kNone, Op::kNone, 3, 4, 3, 1.f, a.data(), 3, b.data(), 4, 0.f, c.data(), 3),
               Error);
}

// A product split over threads (by columns, and by rows where N is narrow) equals the
// one-thread product to a few roundings, and --threads (OpenMP's count) is what it splits over.
TEST(GemmThreads, SplitProductsMatchOneThread) {
  const int before = omp_get_max_threads();
  for (const auto& [m, n] : {std::pair<std::int64_t, std::int64_t>{67, 301}, {301, 67}}) {
    const std::int64_t k = 203;
    const auto a = test::random_vector<float>(m * k, 4), b = test::random_vector<float>(k * n, 5);
    std::vector<float> one(m * n), three(m * n);
    omp_set_num_threads(1);
    EXPECT_EQ(gemm_threads(), 1);
    gemm(Op::kNone, Op::kNone, m, n, k, 1.f, a.data(), k, b.data(), n, 0.f, one.data(), n);
    omp_set_num_threads(3);
    EXPECT_EQ(gemm_threads(), 3);
    gemm(Op::kNone, Op::kNone, m, n, k, 1.f, a.data(), k, b.data(), n, 0.f, three.data(), n);
    EXPECT_LT(test::relative_error(three, one), 1e-6) << m << "x" << n;
  }
  omp_set_num_threads(before);
  EXPECT_NE(blas_description().find("OpenBLAS"), std::string::npos) << blas_description();
}

}  // namespace
}  // namespace oanet::cpu
