// --threads (apply_thread_count, backends/backend_factory.h) sets every pool the CPU networks
// run on: OpenMP's (the reference's loops, the fast network's loops and the parts its products
// split into: host/cpu/blas.h) and Eigen's; 0 leaves them.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Core>

#include "host/cpu/blas.h"
#include "backends/backend_factory.h"

namespace oanet::backends {
namespace {

TEST(ThreadCount, SetsOpenMpEigenAndTheProductSplit) {
  const int before = omp_get_max_threads();
  for (int threads : {1, 3}) {
    apply_thread_count(threads);
    EXPECT_EQ(omp_get_max_threads(), threads);
    EXPECT_EQ(Eigen::nbThreads(), threads);
    EXPECT_EQ(cpu::gemm_threads(), threads);
  }
  apply_thread_count(0);  // leaves them
  EXPECT_EQ(cpu::gemm_threads(), 3);
  apply_thread_count(before);
}

}  // namespace
}  // namespace oanet::backends
