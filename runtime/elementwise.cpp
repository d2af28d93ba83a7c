#include "runtime/elementwise.h"

#include <algorithm>

#include "runtime/errors.h"

namespace oanet::rt {
namespace {

// A 1-D launch of |n| items in workgroups of |local|, folded into x·y groups because one dimension
// holds at most maxComputeWorkGroupCount[0] (65535 on many devices).
Groups grid_for(std::uint64_t n, std::uint32_t local, const DeviceInfo& d) {
  const std::uint32_t groups = groups_for(n, local);
  const std::uint32_t x = std::min(groups, d.max_workgroup_count[0]);
  return {x, groups_for(groups, x), 1};
}

std::uint32_t local_size_1d(const DeviceInfo& d, std::uint32_t wanted) {
  std::uint32_t local = wanted;
  while (local > d.max_workgroup_invocations || local > d.max_workgroup_size[0]) local /= 2;
  return local;
}

void check_floats(const char* what, const BufferRange& r, std::uint64_t n) {
  OANET_CHECK(r.size >= n * sizeof(float), what, " needs ", n, " floats but its range holds ",
              r.size / sizeof(float));
}

}  // namespace

void record_elementwise(Graph& graph, ElementwiseOp op, std::uint32_t n, BufferRange a,
                        BufferRange b, BufferRange y, float alpha, float beta) {
  OANET_CHECK(n > 0, "elementwise: n must be positive");
  check_floats("elementwise a", a, n);
  check_floats("elementwise b", b, n);
  check_floats("elementwise y", y, n);
  const DeviceInfo& d = graph.context().device();
  const std::uint32_t local = local_size_1d(d, 256);
  struct Push {
    std::uint32_t n;
    float alpha, beta;
  };
  graph.dispatch({ShaderId::elementwise, {local, 1, 1}, {static_cast<std::uint32_t>(op)}},
                 {reads(a), reads(b), writes(y)}, Push{n, alpha, beta}, grid_for(n, local, d));
}

void record_reduce_rows(Graph& graph, ReduceOp op, std::uint32_t rows, std::uint32_t cols,
                        BufferRange x, BufferRange y, float scale, std::uint32_t ld) {
  OANET_CHECK(rows > 0 && cols > 0, "reduce_rows: rows=", rows, " cols=", cols, " must be positive");
  const std::uint32_t stride = ld ? ld : cols;
  OANET_CHECK(stride >= cols, "reduce_rows: ld=", ld, " is shorter than cols=", cols);
  check_floats("reduce_rows x", x, std::uint64_t{rows - 1} * stride + cols);
  check_floats("reduce_rows y", y, rows);
  const DeviceInfo& d = graph.context().device();
  // A power of two (the shader's tree needs one), no wider than the rows are long.
  std::uint32_t local = local_size_1d(d, 64);
  while (local > 1 && local / 2 >= cols) local /= 2;
  struct Push {
    std::uint32_t rows, cols, ld;
    float scale;
  };
  const std::uint32_t x_groups = std::min(rows, d.max_workgroup_count[0]);
  graph.dispatch({ShaderId::reduce_rows, {local, 1, 1}, {static_cast<std::uint32_t>(op)}},
                 {reads(x), writes(y)}, Push{rows, cols, stride, scale},
                 {x_groups, groups_for(rows, x_groups), 1});
}

}  // namespace oanet::rt
