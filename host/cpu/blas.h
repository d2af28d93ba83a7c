// The fast CPU network's products on an optimized BLAS: OpenBLAS through CBLAS, row-major, in
// float (sgemm) and double (dgemm). A product splits its output over OpenMP's threads (as many as
// `--threads` set, omp_set_num_threads), each part one single-threaded BLAS call; OpenBLAS's own
// pool is kept at one thread, so the network runs on one pool of threads, not two that spin
// against each other. CBLAS is called directly rather than through Eigen's EIGEN_USE_BLAS: that
// macro changes what Eigen's inline product templates compile to, so translation units built with
// and without it would instantiate the same templates differently across the one shared library
// (api/); and the products here write into strided column blocks with beta = 1, which CBLAS
// states directly.
#pragma once
#include <cstdint>
#include <string>

namespace oanet::cpu {

enum class Op { kNone, kTranspose };

// C = alpha · op(A) · op(B) + beta · C, all row-major: op(A) is M×K, op(B) K×N, C M×N; |lda|,
// |ldb|, |ldc| are the row strides of A, B and C as stored. Throws oanet::Error when a size does
// not fit the BLAS's 32-bit integers.
void gemm(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k, float alpha,
          const float* a, std::int64_t lda, const float* b, std::int64_t ldb, float beta, float* c,
          std::int64_t ldc);
void gemm(Op op_a, Op op_b, std::int64_t m, std::int64_t n, std::int64_t k, double alpha,
          const double* a, std::int64_t lda, const double* b, std::int64_t ldb, double beta,
          double* c, std::int64_t ldc);

// The threads a product outside a parallel region splits over (OpenMP's maximum).
int gemm_threads();

// The library, its build and the kernel it runs on this CPU ("OpenBLAS 0.3.21 … Haswell"), for
// benchmark reports: OPENBLAS_CORETYPE changes the kernel, and with it every figure.
std::string blas_description();

}  // namespace oanet::cpu
