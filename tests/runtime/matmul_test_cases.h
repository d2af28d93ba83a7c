// What the matmul tests share: the stored operand as an Eigen matrix, the tile configurations
// they run on, and the batched conv forward that no tile divides.
#pragma once
#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "runtime/matmul.h"

namespace oanet::test {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The stored (possibly transposed) operand as a row-major rows×cols matrix with leading dim ld.
template <class T>
RowMatrix stored(const std::vector<T>& v, std::size_t base, std::size_t rows, std::size_t cols,
                 std::size_t ld) {
  RowMatrix m(rows, cols);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) m(r, c) = v[base + r * ld + c];
  return m;
}

inline const rt::MatmulConfig kRegisterBlocked{16, 8, 4, 4, 0};
inline const rt::MatmulConfig kSharedTiled{16, 16, 4, 4, 16};
inline const rt::MatmulConfig kOddTiles{8, 4, 3, 5, 7};  // nothing divides anything
// Register-blocked with rows of 6 lanes: never whole subgroups, so A is not shared.
inline const rt::MatmulConfig kRegistersUnshared{6, 2, 4, 4, 0};
// lavapipe's measured best (docs/PERFORMANCE.md): A shared across subgroups, quads of B and C.
inline const rt::MatmulConfig kRegistersWide{8, 1, 32, 16, 0};
// The texel twins (operands bound as uniform texel buffers): quads and single elements through
// texel fetches in both families, A shared and not.
inline const rt::MatmulConfig kRegistersWideTexels{8, 1, 32, 16, 0, true};
inline const rt::MatmulConfig kRegistersUnsharedTexels{6, 2, 4, 4, 0, true};
inline const rt::MatmulConfig kOddTilesTexels{8, 4, 3, 5, 7, true};
inline const rt::MatmulConfig* const kEveryFamily[] = {
    &kRegisterBlocked,         &kSharedTiled,   &kOddTiles,
    &kRegistersUnshared,       &kRegistersWide, &kRegistersWideTexels,
    &kRegistersUnsharedTexels, &kOddTilesTexels};

// A batched conv forward that no tile divides: 3 samples, 13 → 24 channels over 101 points.
inline rt::MatmulOp batched_conv_op() {
  rt::MatmulOp op = rt::matmul_op(24, 13, 101);
  op.batch = 3;
  op.batch_stride_b = 13 * 101;
  return op;
}

// A batched A·Bᵀ no tile divides, the shape of a conv's dW_b = dY_b·X_bᵀ and of DiffPool's
// X_b·E_bᵀ: 3 samples, 24×101 times (13×101)ᵀ (K = 101 leaves a tail of every subgroup chunk).
inline rt::MatmulOp batched_transposed_b_op() {
  rt::MatmulOp op = rt::matmul_op(24, 101, 13, false, true);
  op.batch = 3;
  op.batch_stride_a = 24 * 101;
  op.batch_stride_b = 13 * 101;
  return op;
}

}  // namespace oanet::test
