#include "layers/diff_pool_layer.h"

#include "base/error.h"
#include "layers/pointwise_ops.h"
#include "runtime/matmul.h"

namespace oanet::layers {
namespace {

namespace net = shaders::net;

struct LengthPush {
  std::uint32_t length;
};

struct RowsPush {
  std::uint32_t length, pitch;
};

}  // namespace

void record_diff_pool_softmax(const Recorder& rec, const FeatureMap& z, const FeatureMap* s,
                              const rt::BufferRange& normalizer, const FeatureMap* e_lo) {
  const std::uint32_t wg = rec.tuning().reduce_wg;
  OANET_CHECK(normalizer.size >= 2 * std::uint64_t(z.batch) * z.channels * sizeof(float),
              "diff_pool_softmax: the normalizer range is shorter than B·K float pairs");
  const bool quads =
      z.rows_in_quads() && (!s || s->rows_in_quads()) && (!e_lo || e_lo->rows_in_quads());
  const rt::ShaderModule& shader =
      rt::shader_module(net::diff_pool_softmax_forward, texels_if(rec.texels_for({z.range})));
  // z twice: read (binding 0), and overwritten by e's high half (binding 4).
  rec.graph().dispatch(
      {shader, {wg, 1, 1}, {quads ? 1u : 0u, s ? 1u : 0u, e_lo ? 1u : 0u}},
      {rt::reads(z.range), s ? rt::writes(s->range) : rec.unused(), rt::writes(normalizer),
       e_lo ? rt::writes(e_lo->range) : rec.unused(), rt::read_writes(z.range)},
      RowsPush{z.length, z.row_pitch()}, {z.batch * z.channels, 1, 1}, "diff_pool_softmax");
}

void record_diff_pool_softmax_backward(const Recorder& rec, const FeatureMap& s,
                                       const FeatureMap& ds, const FeatureMap& dz) {
  OANET_CHECK(s.packed() && ds.packed() && dz.packed(),
              "diff_pool_softmax_backward: a training step's maps are packed");
  const std::uint32_t wg = rec.tuning().reduce_wg;
  const bool quads = s.rows_in_quads() && ds.rows_in_quads() && dz.rows_in_quads();
  const rt::ShaderModule& shader = rt::shader_module(
      net::diff_pool_softmax_backward_input, texels_if(rec.texels_for({s.range, ds.range})));
  rec.graph().dispatch({shader, {wg, 1, 1}, {quads ? 1u : 0u}},
                       {rt::reads(s.range), rt::reads(ds.range), rt::writes(dz.range)},
                       LengthPush{s.length}, {s.batch * s.channels, 1, 1},
                       "diff_pool_softmax_backward");
}

DiffPoolLayer::DiffPoolLayer(rt::Context& context, const ModelArenas& arenas,
                             const std::string& name, std::uint32_t batch, std::uint32_t points)
    : embed_(context, arenas, name + ".conv.1", name + ".conv.3", Norms::kInstanceAndBatch, batch) {
  assignment_ = allocate_feature(context, batch, embed_.c_out(), points);
}

void DiffPoolLayer::forward(const Recorder& rec, Workspace& ws, const FeatureMap& x, bool training,
                            const FeatureMap& out) {
  const std::uint32_t k = clusters();
  const FeatureMap embed = ws.pool_logits(x.batch, k, x.length, x.row_pitch());
  embed_.forward(rec, ws, x, training, embed);
  // embed becomes E = exp(z − max) as hi, its lo in pool_exp_lo (where the product takes it), and
  // the normalizer Σ_n E.
  const bool pair = rec.precision() != Precision::kFast;
  const FeatureMap e_lo = ws.pool_exp_lo(x.batch, k, x.length, x.row_pitch());
  const rt::BufferRange normalizer =
      rt::float_range(ws.normalizer, 0, 2 * std::uint64_t(x.batch) * k);
  const FeatureMap assignment = assignment_.map();  // S, for the backward only
  record_diff_pool_softmax(rec, embed, training ? &assignment : nullptr, normalizer,
                           pair ? &e_lo : nullptr);
  // out_b (C×K) = x_b (C×N) · E_bᵀ (N×K) / normalizer: the same as x_b · S_bᵀ, but divided once,
  // after a compensated sum of E in twice float's precision (exact mode), or a sum compensated
  // between chunks of points: of that E in half mode, of E's float in fast mode (whose parity
  // holds with it, where half mode's errors grew: docs/numerics.md). Rounding S first costs the
  // accuracy later stages need. A sum over the N points of rows |pitch| apart: the padding is
  // never read.
  const std::uint32_t pitch = x.row_pitch();
  rt::MatmulOp op;
  op.m = x.channels;
  op.n = k;
  op.k = x.length;
  op.batch = x.batch;
  op.transpose_b = true;  // S_b stored K×N
  op.lda = pitch;
  op.ldb = pitch;
  op.batch_stride_a = x.channels * pitch;
  op.batch_stride_b = k * pitch;
  op.compensated = !rec.fast();
  op.pair = {pair ? &e_lo.range : nullptr, &normalizer};
  rec.matmul(op, x.range, embed.range, out.range);
}

void DiffPoolLayer::backward(const Recorder& rec, Workspace& ws, const FeatureMap& x,
                             const FeatureMap& d_out, const FeatureMap& dx, Store store_dx) {
  const std::uint32_t k = clusters();
  // dx_b (C×N) (+)= d_out_b (C×K) · S_b (K×N).
  rt::MatmulOp dxo;
  dxo.m = x.channels;
  dxo.n = x.length;
  dxo.k = k;
  dxo.batch = x.batch;
  dxo.batch_stride_a = x.channels * k;
  dxo.batch_stride_b = k * x.length;
  dxo.beta = store_dx == Store::kAdd ? 1.0f : 0.0f;
  rec.matmul(dxo, d_out.range, assignment_.map().range, dx.range);
  // dS_b (K×N) = d_out_bᵀ (K×C) · x_b (C×N).
  const FeatureMap d_s = ws.pool_d_assignment(x.batch, k, x.length);
  rt::MatmulOp ds;
  ds.m = k;
  ds.n = x.length;
  ds.k = x.channels;
  ds.batch = x.batch;
  ds.transpose_a = true;  // d_out_b stored C×K
  ds.batch_stride_a = x.channels * k;
  ds.batch_stride_b = x.channels * x.length;
  rec.matmul(ds, d_out.range, x.range, d_s.range);
  const FeatureMap d_embed = ws.pool_d_logits(x.batch, k, x.length);
  record_diff_pool_softmax_backward(rec, assignment_.map(), d_s, d_embed);
  embed_.backward(rec, ws, x, d_embed, dx, Store::kAdd);
}

}  // namespace oanet::layers
