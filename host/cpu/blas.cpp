#include "host/cpu/blas.h"

#include <cblas.h>
#include <omp.h>

#include <algorithm>
#include <limits>
#include <mutex>

#include "base/error.h"

namespace oanet::cpu {
namespace {

// Products smaller than this run on one thread: a parallel region costs more than the work.
constexpr double kParallelFlops = 4e6;
// A split along N keeps at least this many columns per thread (a full register tile of every
// kernel), else the split runs along M.
constexpr std::int64_t kMinColumnsPerThread = 64;

blasint checked(std::int64_t value, const char* what) {
  OANET_CHECK(value >= 0 && value <= std::numeric_limits<blasint>::max(), "gemm: ", what, " = ",
              value, " does not fit the BLAS's ", sizeof(blasint) * 8,
              "-bit sizes; use a smaller batch or fewer correspondences");
  return static_cast<blasint>(value);
}

CBLAS_TRANSPOSE cblas_op(Op op) { return op == Op::kNone ? CblasNoTrans : CblasTrans; }

// The row strides cover the rows as stored (a stride of 0 is refused by the BLAS even for an empty
// operand, hence at least 1).
void check_strides(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k,
                   std::int64_t lda, std::int64_t ldb, std::int64_t ldc) {
  OANET_CHECK(lda >= std::max<std::int64_t>(1, op_a == Op::kNone ? k : m) &&
                  ldb >= std::max<std::int64_t>(1, op_b == Op::kNone ? n : k) &&
                  ldc >= std::max<std::int64_t>(1, n),
              "gemm: row strides ", lda, ", ", ldb, ", ", ldc, " are shorter than the rows of an ",
              m, "x", k, " by ", k, "x", n, " product");
}

void blas_call(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k, float alpha,
               const float* a, std::int64_t lda, const float* b, std::int64_t ldb, float beta,
               float* c, std::int64_t ldc) {
  cblas_sgemm(CblasRowMajor, cblas_op(op_a), cblas_op(op_b), blasint(m), blasint(n), blasint(k),
              alpha, a, blasint(lda), b, blasint(ldb), beta, c, blasint(ldc));
}

void blas_call(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k, double alpha,
               const double* a, std::int64_t lda, const double* b, std::int64_t ldb, double beta,
               double* c, std::int64_t ldc) {
  cblas_dgemm(CblasRowMajor, cblas_op(op_a), cblas_op(op_b), blasint(m), blasint(n), blasint(k),
              alpha, a, blasint(lda), b, blasint(ldb), beta, c, blasint(ldc));
}

// OpenBLAS's own pool stays at one thread: the products below split their output over OpenMP's
// threads, the pool every other loop of the network runs on. Two pools on the same cores spin
// against each other (docs/PERFORMANCE.md 2026-12-24).
void single_threaded_blas() {
  static std::once_flag once;
  std::call_once(once, [] { openblas_set_num_threads(1); });
}

// Each OpenMP thread computes one part of C: a range of columns (B's and C's), or where N is
// too narrow a range of rows (A's and C's). Each element is one BLAS call's sum over all of K:
// no partial sums are added across threads.
template <class T>
void split_gemm(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k, T alpha,
                const T* a, std::int64_t lda, const T* b, std::int64_t ldb, T beta, T* c,
                std::int64_t ldc) {
  check_strides(op_a, op_b, m, n, k, lda, ldb, ldc);
  for (std::int64_t v : {m, n, k, lda, ldb, ldc}) checked(v, "a size");
  if (m == 0 || n == 0) return;
  single_threaded_blas();
  const int threads = omp_in_parallel() ? 1 : omp_get_max_threads();
  if (threads == 1 || 2.0 * double(m) * double(n) * double(k) < kParallelFlops) {
    blas_call(op_a, op_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
    return;
  }
  const bool by_columns = n >= kMinColumnsPerThread * threads;
#pragma omp parallel num_threads(threads)
  {
    const std::int64_t t = omp_get_thread_num(), parts = omp_get_num_threads();
    const std::int64_t extent = by_columns ? n : m;
    const std::int64_t first = extent * t / parts, last = extent * (t + 1) / parts;
    if (last > first) {
      if (by_columns)
        blas_call(op_a, op_b, m, last - first, k, alpha, a, lda,
                  op_b == Op::kNone ? b + first : b + first * ldb, ldb, beta, c + first, ldc);
      else
        blas_call(op_a, op_b, last - first, n, k, alpha,
                  op_a == Op::kNone ? a + first * lda : a + first, lda, b, ldb, beta,
                  c + first * ldc, ldc);
    }
  }
}

}  // namespace

void gemm(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k, float alpha,
          const float* a, std::int64_t lda, const float* b, std::int64_t ldb, float beta, float* c,
          std::int64_t ldc) {
  split_gemm(op_a, op_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

void gemm(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k, double alpha,
          const double* a, std::int64_t lda, const double* b, std::int64_t ldb, double beta,
          double* c, std::int64_t ldc) {
  split_gemm(op_a, op_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

int gemm_threads() { return omp_in_parallel() ? 1 : omp_get_max_threads(); }

std::string blas_description() {
  single_threaded_blas();
  return std::string(openblas_get_config()) + ", kernel " + openblas_get_corename() + ", " +
         std::to_string(openblas_get_num_threads()) + " thread per product part";
}

}  // namespace oanet::cpu
