// The pooling layers' products in the fast CPU network: a map times the assignment S, in double
// (dgemm) as the reference computes them, each output rounded once to T. DiffPool's sum runs over
// the N points and DiffUnpool's reads S at full precision: both are what the later stages are
// sensitive to (docs/numerics.md), so these stay in double where every conv is sgemm.
#pragma once
#include <cstdint>

#include "host/cpu/blas.h"

namespace oanet::cpu {

// |c| (M×N) = |a| (M×K) · op(|s|), where op(s) is K×N: |s| is K×N (Op::kNone) or N×K
// (Op::kTranspose), row-major, in double.
template <class T>
void product_with_assignment(T* c, const T* a, const double* s, Op op_s, std::int64_t m,
                             std::int64_t n, std::int64_t k);

}  // namespace oanet::cpu
