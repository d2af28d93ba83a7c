// The elementwise kernel and the row reduction against plain loops in double.
// Tolerance: elementwise results are one or two float operations from exact (≤ 2⁻²³ relative),
// so 1e-6; a row sum of C terms errs by about √C·2⁻²⁴ relative to max|y|, so 1e-5 at C ≤ 5000.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "runtime/elementwise.h"
#include "tests/runtime/vulkan_test_context.h"
#include "tests/support/compare.h"

namespace oanet::test {
namespace {

class ElementwiseTest : public VulkanTest {};

double apply(rt::ElementwiseOp op, double a, double b, double alpha, double beta) {
  switch (op) {
    case rt::ElementwiseOp::Axpby: return alpha * a + beta * b;
    case rt::ElementwiseOp::Multiply: return a * b;
    case rt::ElementwiseOp::Relu: return std::max(a, 0.0);
    case rt::ElementwiseOp::ReluBackward: return b > 0 ? a : 0.0;
  }
  return 0.0;
}

// Kernel: elementwise.
TEST_F(ElementwiseTest, EveryOpOnAnOddLength) {
  const std::uint32_t n = 1237;
  const auto a = random_vector<float>(n, 1), b = random_vector<float>(n, 2);
  rt::Buffer a_buf = ctx().allocate_array<float>(n), b_buf = ctx().allocate_array<float>(n);
  rt::Buffer y_buf = ctx().allocate_array<float>(n);
  ctx().upload(a_buf, a);
  ctx().upload(b_buf, b);
  for (auto op : {rt::ElementwiseOp::Axpby, rt::ElementwiseOp::Multiply, rt::ElementwiseOp::Relu,
                  rt::ElementwiseOp::ReluBackward}) {
    rt::Graph g(ctx());
    rt::record_elementwise(g, op, n, rt::whole(a_buf), rt::whole(b_buf), rt::whole(y_buf), 0.5f, -2.0f);
    g.run();
    std::vector<double> expected(n);
    for (std::uint32_t i = 0; i < n; ++i) expected[i] = apply(op, a[i], b[i], 0.5, -2.0);
    EXPECT_LE(relative_error(ctx().download<float>(y_buf), expected), 1e-6) << int(op);
  }
}

TEST_F(ElementwiseTest, InPlaceOnALengthBeyondOneGridRow) {
  // More than 65535 workgroups of 256 would not fit one dimension on some devices: 2-D grid.
  const std::uint32_t n = 300001;
  const auto a = random_vector<float>(n, 3);
  rt::Buffer a_buf = ctx().allocate_array<float>(n);
  ctx().upload(a_buf, a);
  rt::Graph g(ctx());
  rt::record_elementwise(g, rt::ElementwiseOp::Axpby, n, rt::whole(a_buf), rt::whole(a_buf),
                         rt::whole(a_buf), 2.0f, 1.0f);  // a = 3a
  g.run();
  std::vector<double> expected(a.begin(), a.end());
  for (auto& v : expected) v *= 3.0;
  EXPECT_LE(relative_error(ctx().download<float>(a_buf), expected), 1e-6);
}

class ReduceRowsTest : public VulkanTest {};

void check_reduce(rt::Context& ctx, rt::ReduceOp op, std::uint32_t rows, std::uint32_t cols,
                  std::uint32_t ld, float scale) {
  const auto x = random_vector<float>(std::size_t{rows - 1} * ld + cols, rows + cols);
  rt::Buffer x_buf = ctx.allocate_array<float>(x.size()), y_buf = ctx.allocate_array<float>(rows);
  ctx.upload(x_buf, x);
  rt::Graph g(ctx);
  rt::record_reduce_rows(g, op, rows, cols, rt::whole(x_buf), rt::whole(y_buf), scale, ld);
  g.run();
  std::vector<double> expected(rows);
  for (std::uint32_t r = 0; r < rows; ++r) {
    double acc = op == rt::ReduceOp::Max ? -1e300 : 0.0;
    for (std::uint32_t c = 0; c < cols; ++c) {
      const double v = x[std::size_t{r} * ld + c];
      acc = op == rt::ReduceOp::Max ? std::max(acc, v) : op == rt::ReduceOp::Sum ? acc + v : acc + v * v;
    }
    expected[r] = scale * acc;
  }
  EXPECT_LE(relative_error(ctx.download<float>(y_buf), expected), 1e-5)
      << "op " << int(op) << " rows " << rows << " cols " << cols << " ld " << ld;
}

// Kernel: reduce_rows.
TEST_F(ReduceRowsTest, SumMaxSumOfSquaresOnOddShapes) {
  for (auto op : {rt::ReduceOp::Sum, rt::ReduceOp::Max, rt::ReduceOp::SumOfSquares}) {
    check_reduce(ctx(), op, 1, 1, 1, 1.0f);
    check_reduce(ctx(), op, 7, 13, 13, 1.0f);
    check_reduce(ctx(), op, 129, 2000, 2003, 0.5f);  // padded rows
    check_reduce(ctx(), op, 3, 5000, 5000, 1.0f / 5000);
  }
}

}  // namespace
}  // namespace oanet::test
