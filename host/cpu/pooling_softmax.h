// The pooling layers' softmaxes in the fast CPU network, computed in double as the reference
// computes them (diff_pool.cpp: rounding the assignment to float before its product over the
// points is what costs the later stages their accuracy, docs/numerics.md), and their backward.
// |s| and |logits| are K×N row-major: rows are clusters, columns points.
#pragma once
#include <cstdint>

namespace oanet::cpu {

// |s| (double) = the softmax of |logits| over each row (DiffPool: over the points), shifted by
// the row's maximum; |rounded| = s rounded to T (may be |logits| itself).
template <class T>
void softmax_rows(double* s, T* rounded, const T* logits, std::int64_t k, std::int64_t n);
// The same over each column (DiffUnpool: over the clusters).
template <class T>
void softmax_columns(double* s, T* rounded, const T* logits, std::int64_t k, std::int64_t n);

// |d|: dL/dS on entry, dL/dlogits on exit, S ⊙ (d − Σ d ⊙ S) along each row / column, the sums
// in double; |s| is the softmax as stored (rounded to T).
template <class T>
void softmax_rows_backward(T* d, const T* s, std::int64_t k, std::int64_t n);
template <class T>
void softmax_columns_backward(T* d, const T* s, std::int64_t k, std::int64_t n);

}  // namespace oanet::cpu
