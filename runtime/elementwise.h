// Recording the elementwise kernel (shaders/elementwise.comp) and the row reduction
// (shaders/reduce_rows.comp). Both check their ranges against the element counts.
#pragma once
#include <cstdint>

#include "runtime/graph.h"

namespace oanet::rt {

enum class ElementwiseOp : std::uint32_t {
  Axpby = 0,         // y = alpha·a + beta·b
  Multiply = 1,      // y = a·b
  Relu = 2,          // y = max(a, 0); b is ignored (pass a)
  ReluBackward = 3,  // y = b > 0 ? a : 0 (a = d_out, b = forward input)
};

// y[i] = op(a[i], b[i]) for i < n. y may equal a or b.
void record_elementwise(Graph& graph, ElementwiseOp op, std::uint32_t n, BufferRange a,
                        BufferRange b, BufferRange y, float alpha = 1.0f, float beta = 1.0f);

enum class ReduceOp : std::uint32_t { Sum = 0, Max = 1, SumOfSquares = 2 };

// y[r] = scale · reduce_c x[r·ld + c] for r < rows, c < cols (ld = 0 means cols).
void record_reduce_rows(Graph& graph, ReduceOp op, std::uint32_t rows, std::uint32_t cols,
                        BufferRange x, BufferRange y, float scale = 1.0f, std::uint32_t ld = 0);

}  // namespace oanet::rt
