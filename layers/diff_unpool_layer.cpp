#include "layers/diff_unpool_layer.h"

#include "base/error.h"
#include "layers/pointwise_ops.h"
#include "runtime/matmul.h"

namespace oanet::layers {
namespace {

namespace net = shaders::net;

struct ColumnsPush {
  std::uint32_t batch, clusters, points;
};

}  // namespace

void record_diff_unpool_softmax(const Recorder& rec, const FeatureMap& z_map,
                                const FeatureMap* s_map, const rt::BufferRange& normalizer,
                                const FeatureMap& e_lo_map) {
  // A softmax of each column alone: over the padding columns too (normalizers B×pitch), so that
  // the maps are read as quads.
  const FeatureMap z = z_map.padded(), e_lo = e_lo_map.padded();
  const FeatureMap s_padded = s_map ? s_map->padded() : FeatureMap{};
  const FeatureMap* s = s_map ? &s_padded : nullptr;
  const std::uint32_t wg = rec.tuning().reduce_wg;
  OANET_CHECK(normalizer.size >= 2 * std::uint64_t(z.batch) * z.length * sizeof(float),
              "diff_unpool_softmax: the normalizer range is shorter than B·N float pairs");
  const bool quads = z.rows_in_quads() && (!s || s->rows_in_quads()) && e_lo.rows_in_quads();
  const rt::ShaderModule& shader = rt::shader_module(
      net::diff_unpool_softmax_forward, texels_if(rec.texels_for({z.range})));
  // z twice: read (binding 0), and overwritten by e's high half (binding 4).
  rec.graph().dispatch(
      {shader, {wg, 1, 1}, {quads ? 1u : 0u, s ? 1u : 0u}},
      {rt::reads(z.range), s ? rt::writes(s->range) : rec.unused(), rt::writes(normalizer),
       rt::writes(e_lo.range), rt::read_writes(z.range)},
      ColumnsPush{z.batch, z.channels, z.length},
      {rt::groups_for(std::uint64_t(z.batch) * z.length / (quads ? 4 : 1), wg), 1, 1},
      "diff_unpool_softmax");
}

void record_diff_unpool_softmax_backward(const Recorder& rec, const FeatureMap& s,
                                         const FeatureMap& ds, const FeatureMap& dz) {
  OANET_CHECK(s.packed() && ds.packed() && dz.packed(),
              "diff_unpool_softmax_backward: a training step's maps are packed");
  const std::uint32_t wg = rec.tuning().reduce_wg;
  const bool quads = s.rows_in_quads() && ds.rows_in_quads() && dz.rows_in_quads();
  const rt::ShaderModule& shader = rt::shader_module(
      net::diff_unpool_softmax_backward_input, texels_if(rec.texels_for({s.range, ds.range})));
  rec.graph().dispatch(
      {shader, {wg, 1, 1}, {quads ? 1u : 0u}},
      {rt::reads(s.range), rt::reads(ds.range), rt::writes(dz.range)},
      ColumnsPush{s.batch, s.channels, s.length},
      {rt::groups_for(std::uint64_t(s.batch) * s.length / (quads ? 4 : 1), wg), 1, 1},
      "diff_unpool_softmax_backward");
}

DiffUnpoolLayer::DiffUnpoolLayer(rt::Context& context, const ModelArenas& arenas,
                                 const std::string& name, std::uint32_t batch, std::uint32_t points)
    : embed_(context, arenas, name + ".conv.1", name + ".conv.3", Norms::kInstanceAndBatch, batch) {
  assignment_ = allocate_feature(context, batch, embed_.c_out(), points);
}

void DiffUnpoolLayer::forward(const Recorder& rec, Workspace& ws, const FeatureMap& x_up,
                              const FeatureMap& x_down, bool training, const FeatureMap& out,
                              std::uint32_t out_offset) {
  // Every column alone (the softmax over the clusters of each point, the product's columns): over
  // the padding columns too, n = the row pitch.
  const std::uint32_t k = clusters(), c = x_down.channels, n = x_up.row_pitch();
  const FeatureMap embed = ws.pool_logits(x_up.batch, k, x_up.length, n);
  embed_.forward(rec, ws, x_up, training, embed);
  // embed becomes E = exp(z − max) as hi, its lo in pool_exp_lo, and the
  // normalizer Σ_k E.
  const FeatureMap e_lo = ws.pool_exp_lo(x_up.batch, k, x_up.length, n);
  const rt::BufferRange normalizer =
      rt::float_range(ws.normalizer, 0, 2 * std::uint64_t(x_up.batch) * n);
  OANET_CHECK(out.row_pitch() == n, "diff_unpool: an output with rows ", out.row_pitch(),
              " apart for an input's ", n);
  const FeatureMap assignment = assignment_.map();  // S, for the backward only
  record_diff_unpool_softmax(rec, embed, training ? &assignment : nullptr, normalizer, e_lo);
  // out_b[offset:offset+C] (C×N) = x_down_b (C×K) · E_b (K×N) / normalizer, divided once after a
  // compensated sum, or one compensated between chunks in fast mode (why: diff_pool_layer.cpp).
  rt::MatmulOp op;
  op.m = c;
  op.n = n;
  op.k = k;
  op.batch = x_up.batch;
  op.batch_stride_a = c * k;
  op.batch_stride_b = k * n;
  op.batch_stride_c = out.channels * n;
  op.offset_c = out_offset * n;
  op.compensated = !rec.fast();
  op.pair = {&e_lo.range, &normalizer};
  rec.matmul(op, x_down.range, embed.range, out.range);
}

void DiffUnpoolLayer::backward(const Recorder& rec, Workspace& ws, const FeatureMap& x_up,
                               const FeatureMap& x_down, const FeatureMap& d_out,
                               std::uint32_t offset, const FeatureMap& d_up,
                               const FeatureMap& d_down) {
  OANET_CHECK(x_up.packed() && d_out.packed(),
              "diff_unpool backward: a training step's maps are packed");
  const std::uint32_t k = clusters(), c = x_down.channels, n = x_up.length;
  // d_down_b (C×K) = d_out_b (C×N) · S_bᵀ (N×K).
  rt::MatmulOp dd;
  dd.m = c;
  dd.n = k;
  dd.k = n;
  dd.batch = x_up.batch;
  dd.transpose_b = true;  // S_b stored K×N
  dd.batch_stride_a = d_out.channels * n;
  dd.offset_a = offset * n;
  dd.batch_stride_b = k * n;
  rec.matmul(dd, d_out.range, assignment_.map().range, d_down.range);
  // dS_b (K×N) = x_down_bᵀ (K×C) · d_out_b (C×N).
  const FeatureMap d_s = ws.pool_d_assignment(x_up.batch, k, n);
  rt::MatmulOp ds;
  ds.m = k;
  ds.n = n;
  ds.k = c;
  ds.batch = x_up.batch;
  ds.transpose_a = true;  // x_down_b stored C×K
  ds.batch_stride_a = c * k;
  ds.batch_stride_b = d_out.channels * n;
  ds.offset_b = offset * n;
  rec.matmul(ds, x_down.range, d_out.range, d_s.range);
  const FeatureMap d_embed = ws.pool_d_logits(x_up.batch, k, n);
  record_diff_unpool_softmax_backward(rec, assignment_.map(), d_s, d_embed);
  embed_.backward(rec, ws, x_up, d_embed, d_up, Store::kAdd);
}

}  // namespace oanet::layers
