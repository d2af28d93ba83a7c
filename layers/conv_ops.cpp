#include "layers/conv_ops.h"

#include "base/error.h"
#include "layers/pointwise_ops.h"
#include "runtime/matmul.h"

namespace oanet::layers {

namespace {

// Every column of a 1×1 convolution is its own: the product runs over the padding columns too
// (FeatureMap::padded), so that it reads and writes quads whatever N.
rt::MatmulOp conv_forward_op(const ConvViews& conv, const FeatureMap& in, const FeatureMap& out,
                             Store store) {
  const FeatureMap x = in.padded(), y = out.padded();
  OANET_CHECK(x.channels == conv.c_in && y.channels == conv.c_out && x.length == y.length &&
                  x.batch == y.batch && in.length == out.length,
              "conv ", conv.c_in, "→", conv.c_out, ": input has ", x.channels, " channels, output ",
              y.channels);
  rt::MatmulOp op;
  op.m = conv.c_out;
  op.n = x.length;
  op.k = conv.c_in;
  op.batch = x.batch;
  op.batch_stride_a = 0;  // shared weights
  op.batch_stride_b = conv.c_in * x.length;
  op.beta = store == Store::kAdd ? 1.0f : 0.0f;
  return op;
}

}  // namespace

void record_conv_forward(const Recorder& rec, const ConvViews& conv, const FeatureMap& x,
                         const FeatureMap& y, Store store) {
  rt::MatmulOp op = conv_forward_op(conv, x, y, store);
  // Exact: compensated, the bias and residual inside the sum, rounded once: float32 sums over the
  // input channels (up to the 500 clusters of OAFilter's mixing conv) cost later stages the
  // accuracy the published parity needs (docs/numerics.md).
  op.compensated = !rec.fast();
  op.epilogue.bias = &conv.bias;
  rec.matmul(op, conv.weight, x.range, y.range);
}

void record_conv_forward_affine_relu(const Recorder& rec, const ConvViews& conv,
                                     const FeatureMap& x, const rt::BufferRange& affine,
                                     const FeatureMap& y, const FeatureMap* residual) {
  OANET_CHECK(rec.fast(), "conv: the fused norm operand is a fast-mode kernel");
  OANET_CHECK(!residual || (residual->batch == y.batch && residual->channels == y.channels &&
                            residual->length == y.length && residual->row_pitch() == y.row_pitch()),
              "conv: a residual of ", residual ? residual->channels : 0,
              " channels for an output of ", y.channels);
  rt::MatmulOp op = conv_forward_op(conv, x, y, Store::kOverwrite);
  op.prologue.affine_relu = &affine;
  op.epilogue = {&conv.bias, residual ? &residual->range : nullptr};
  rec.matmul(op, conv.weight, x.range, y.range);
}

void record_conv_backward(const Recorder& rec, const ConvViews& conv, const FeatureMap& x,
                          const FeatureMap& dy, const FeatureMap* dx, Store store_dx,
                          Workspace& workspace, const rt::BufferRange* x_affine) {
  OANET_CHECK(!x_affine || rec.fast(), "conv: the fused norm operand is a fast-mode kernel");
  OANET_CHECK(x.packed() && dy.packed() && (!dx || dx->packed()),
              "conv backward: a training step's maps are packed (rows as long as L)");
  // dW_b = dY_b (C_out×L) · X_bᵀ (L×C_in).
  rt::MatmulOp w;
  w.m = conv.c_out;
  w.n = conv.c_in;
  w.k = x.length;
  w.batch = x.batch;
  w.transpose_b = true;  // X_b is stored C_in×L = N×K
  w.batch_stride_a = conv.c_out * x.length;
  w.batch_stride_b = conv.c_in * x.length;
  w.prologue.affine_relu = x_affine;
  const std::uint64_t size = std::uint64_t(conv.c_out) * conv.c_in;
  if (x.batch == 1) {
    rec.matmul(w, dy.range, x.range, conv.d_weight);
  } else {
    const rt::BufferRange scratch = rt::float_range(workspace.d_weight, 0, size * x.batch);
    rec.matmul(w, dy.range, x.range, scratch);
    record_batch_sum(rec, scratch, x.batch, static_cast<std::uint32_t>(size), conv.d_weight);
  }
  record_conv_bias_gradient(rec, dy, conv.d_bias);
  if (dx == nullptr) return;
  // dX_b = Wᵀ (C_in×C_out) · dY_b (C_out×L).
  rt::MatmulOp d;
  d.m = conv.c_in;
  d.n = x.length;
  d.k = conv.c_out;
  d.batch = x.batch;
  d.transpose_a = true;  // W is stored C_out×C_in = K×M
  d.batch_stride_a = 0;
  d.batch_stride_b = conv.c_out * x.length;
  d.beta = store_dx == Store::kAdd ? 1.0f : 0.0f;
  rec.matmul(d, conv.weight, dy.range, dx->range);
}

}  // namespace oanet::layers
