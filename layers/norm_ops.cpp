#include "layers/norm_ops.h"

#include <utility>
#include <vector>

#include "base/error.h"
#include "layers/float_pair.h"
#include "layers/rank_sync_ops.h"

namespace oanet::layers {

namespace {

namespace net = shaders::net;

struct StatsPush {
  std::uint32_t batch, channels, length;
  float pre_eps, pre_eps_lo, momentum;
  std::uint32_t pitch;
};

// The forward kernels take each ε as a float pair, the backward kernels its hi part.
const FloatPair kInEps = float_pair(kInstanceNormEpsilon), kBnEps = float_pair(kBatchNormEpsilon);

struct ApplyPush {
  std::uint32_t batch, channels, length;
  float in_eps, in_eps_lo, bn_eps, bn_eps_lo;
};

struct ChainPush {
  std::uint32_t batch, channels, length;
  float in_eps, bn_eps;
};

ChainPush chain_push(const FeatureMap& x) {
  return {x.batch, x.channels, x.length, kInEps.hi, kBnEps.hi};
}

rt::BufferRange bn_mean_of(const NormChain& chain, const NormStats& stats, bool training) {
  return training ? rt::whole(stats.bn_mean) : chain.bn.running_mean;
}
rt::BufferRange bn_var_of(const NormChain& chain, const NormStats& stats, bool training) {
  return training ? rt::whole(stats.bn_var) : chain.bn.running_var;
}

// Data-parallel training: this rank's batch statistics → the global batch's, then what the
// statistics kernel left undone (batch_norm_rank_finish.comp): the running statistics and, in the
// fast mode (|affine|), the chain's affine map.
void record_rank_finish(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                        NormStats& stats, bool affine) {
  struct Push {
    std::uint32_t batch, channels;
    float count, in_eps, bn_eps, momentum;
  };
  const std::uint64_t g_count = x.channels;
  record_global_moments(rec, rt::float_range(stats.bn_mean, 0, 2 * g_count),
                        rt::float_range(stats.bn_var, 0, 2 * g_count), x.channels,
                        "BatchNorm statistics of " + std::to_string(x.channels) + " channels");
  const bool in = affine && chain.instance_norm();
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  const double count = double(x.batch) * x.length * rec.rank_sync().ranks->size();
  rec.graph().dispatch(
      {rt::shader_module(net::batch_norm_rank_finish),
       {wg, 1, 1},
       {affine ? 1u : 0u, in ? 1u : 0u}},
      {rt::reads(stats.bn_mean), rt::reads(stats.bn_var), rt::read_writes(chain.bn.running_mean),
       rt::read_writes(chain.bn.running_var), in ? rt::reads(stats.in_mean) : rec.unused(),
       in ? rt::reads(stats.in_var) : rec.unused(),
       affine ? rt::reads(chain.bn.gamma) : rec.unused(),
       affine ? rt::reads(chain.bn.beta) : rec.unused(),
       rt::writes(stats.affine)},  // declared written even where !affine: never the placeholder
      Push{x.batch, x.channels, static_cast<float>(count), float(kInstanceNormEpsilon),
           float(kBatchNormEpsilon), kBatchNormMomentum},
      {(x.channels + wg - 1) / wg, 1, 1}, "batch_norm_rank_finish");
}

void record_statistics(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                       NormStats& stats, bool training) {
  const std::uint32_t wg = rec.tuning().reduce_wg;
  if (chain.instance_norm()) {
    rec.graph().dispatch(
        {rt::shader_module(net::channel_stats_forward), {wg, 1, 1}, {1, 0, 0}},
        {rt::reads(x.range), rec.unused(), rec.unused(), rt::writes(stats.in_mean),
         rt::writes(stats.in_var), rec.unused(), rec.unused()},
        StatsPush{x.batch, x.channels, x.length, kInEps.hi, kInEps.lo, 0.0f, x.row_pitch()},
        {x.batch * x.channels, 1, 1}, "instance_norm_stats");
  }
  if (!training) return;
  const std::uint32_t pre = chain.instance_norm() ? 1 : 0;
  const std::uint32_t update_running = rec.synced() ? 0 : 1;  // after the exchange instead
  rec.graph().dispatch(
      {rt::shader_module(net::channel_stats_forward), {wg, 1, 1}, {0, pre, update_running}},
      {rt::reads(x.range), pre ? rt::reads(stats.in_mean) : rec.unused(),
       pre ? rt::reads(stats.in_var) : rec.unused(), rt::writes(stats.bn_mean),
       rt::writes(stats.bn_var), rt::read_writes(chain.bn.running_mean),
       rt::read_writes(chain.bn.running_var)},
      StatsPush{x.batch, x.channels, x.length, kInEps.hi, kInEps.lo, kBatchNormMomentum,
                x.row_pitch()},
      {x.channels, 1, 1}, "batch_norm_stats");
  if (rec.synced()) record_rank_finish(rec, chain, x, stats, /*affine=*/false);
}

rt::Binding in_mean_binding(const Recorder& rec, const NormChain& chain, const NormStats& s) {
  return chain.instance_norm() ? rt::reads(s.in_mean) : rec.unused();
}
rt::Binding in_var_binding(const Recorder& rec, const NormChain& chain, const NormStats& s) {
  return chain.instance_norm() ? rt::reads(s.in_var) : rec.unused();
}

// norm_affine_forward's binding of an InstanceNorm statistic: none, read (computed by
// instance_norm_moments_forward) or written (computed by itself).
rt::Binding in_stats(const Recorder& rec, bool in, bool from_rows, const rt::Buffer& statistic) {
  if (!in) return rec.unused();
  return from_rows ? rt::reads(statistic) : rt::read_writes(statistic);
}

// The fast mode's InstanceNorm statistics of x into |stats|, one workgroup per (b, g) row; with
// |eval_chain| (an eval forward) each row's affine map of that chain too.
void record_instance_norm_moments(const Recorder& rec, const FeatureMap& x, NormStats& stats,
                                  bool texels, const NormChain* eval_chain) {
  struct Push {
    std::uint32_t rows, length, pitch, channels;
    float in_eps, bn_eps;
  };
  const std::uint32_t rows = x.batch * x.channels;
  std::vector<rt::Binding> bindings = {rt::reads(x.range), rt::writes(stats.in_mean),
                                       rt::writes(stats.in_var)};
  if (eval_chain) {
    const BatchNormViews& bn = eval_chain->bn;
    bindings.insert(bindings.end(),
                    {rt::reads(bn.running_mean), rt::reads(bn.running_var), rt::reads(bn.gamma),
                     rt::reads(bn.beta), rt::writes(stats.affine)});
  } else {
    bindings.insert(bindings.end(), 5, rec.unused());
  }
  rec.graph().dispatch({rt::shader_module(net::instance_norm_moments_forward, texels_if(texels)),
                        {rec.tuning().reduce_wg, 1, 1},
                        {x.rows_in_quads() ? 1u : 0u, eval_chain ? 1u : 0u}},
                       std::move(bindings),
                       Push{rows, x.length, x.row_pitch(), x.channels, float(kInstanceNormEpsilon),
                            float(kBatchNormEpsilon)},
                       {rows, 1, 1}, "instance_norm_moments");
}

}  // namespace

NormStats allocate_norm_stats(rt::Context& context, std::uint32_t batch, std::uint32_t channels,
                              Norms norms) {
  NormStats s;
  if (norms == Norms::kInstanceAndBatch) {
    s.in_mean = allocate_floats(context, 2 * std::uint64_t(batch) * channels);
    s.in_var = allocate_floats(context, 2 * std::uint64_t(batch) * channels);
  }
  s.bn_mean = allocate_floats(context, 2 * std::uint64_t(channels));
  s.bn_var = allocate_floats(context, 2 * std::uint64_t(channels));
  s.affine = allocate_floats(context, 2 * std::uint64_t(batch) * channels);
  return s;
}

void record_norm_relu_forward(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                              NormStats& stats, bool training, const FeatureMap& y) {
  OANET_CHECK(x.count() == y.count(), "norm_relu: output of ", y.count(),
              " values for an input of ", x.count());
  record_statistics(rec, chain, x, stats, training);
  record_norm_relu_apply(rec, chain, x, stats, training, y);
}

void record_norm_affine(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                        NormStats& stats, bool training) {
  struct Push {
    std::uint32_t batch, channels, length;
    float in_eps, bn_eps, momentum;
    std::uint32_t pitch;
  };
  OANET_CHECK(stats.affine.size_bytes() >= 2 * x.batch * std::uint64_t(x.channels) * sizeof(float),
              "norm_affine: statistics allocated for a smaller batch than ", x.batch);
  const std::uint32_t wg = rec.tuning().reduce_wg;
  const bool in = chain.instance_norm();
  const bool synced = training && rec.synced();
  const bool texels = rec.texels_for({x.range});
  // With one sample the kernel's workgroup per channel is one per row already: the rows' own
  // dispatch would only add a dispatch (docs/PERFORMANCE.md). Past the device's group count the
  // kernel's loop over the samples takes them.
  const bool in_from_rows =
      in && x.batch > 1 &&
      std::uint64_t(x.batch) * x.channels <= rec.graph().context().device().max_workgroup_count[0];
  if (in_from_rows) {
    record_instance_norm_moments(rec, x, stats, texels, training ? nullptr : &chain);
    if (!training) return;  // the affine map came with the rows' statistics
  }
  rec.graph().dispatch(
      {rt::shader_module(net::norm_affine_forward, texels_if(texels)),
       {wg, 1, 1},
       {in ? 1u : 0u, training ? 1u : 0u, synced ? 1u : 0u, x.rows_in_quads() ? 1u : 0u,
        in_from_rows ? 1u : 0u}},
      {rt::reads(x.range), in_stats(rec, in, in_from_rows, stats.in_mean),
       in_stats(rec, in, in_from_rows, stats.in_var),
       training ? rt::writes(stats.bn_mean) : rec.unused(),
       training ? rt::writes(stats.bn_var) : rec.unused(),
       training ? rt::read_writes(chain.bn.running_mean) : rt::reads(chain.bn.running_mean),
       training ? rt::read_writes(chain.bn.running_var) : rt::reads(chain.bn.running_var),
       rt::reads(chain.bn.gamma), rt::reads(chain.bn.beta), rt::writes(stats.affine)},
      Push{x.batch, x.channels, x.length, float(kInstanceNormEpsilon), float(kBatchNormEpsilon),
           kBatchNormMomentum, x.row_pitch()},
      {x.channels, 1, 1}, "norm_affine");
  if (synced) record_rank_finish(rec, chain, x, stats, /*affine=*/true);
}

void record_norm_relu_apply(const Recorder& rec, const NormChain& chain, const FeatureMap& in,
                            const NormStats& stats, bool training, const FeatureMap& out) {
  OANET_CHECK(!rec.fast(), "norm_relu: the fast mode applies the chain in the convolutions");
  OANET_CHECK(in.row_pitch() == out.row_pitch(), "norm_relu: rows ", out.row_pitch(),
              " apart for an input's ", in.row_pitch());
  // Elementwise: the padding columns too (per row, from the row's statistics).
  const FeatureMap x = in.padded(), y = out.padded();
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  rec.graph().dispatch(
      {rt::shader_module(net::norm_relu_forward),
       {wg, 1, 1},
       {chain.instance_norm() ? 1u : 0u, training ? 1u : 0u}},
      {rt::reads(x.range), in_mean_binding(rec, chain, stats), in_var_binding(rec, chain, stats),
       rt::reads(bn_mean_of(chain, stats, training)), rt::reads(bn_var_of(chain, stats, training)),
       rt::reads(chain.bn.gamma), rt::reads(chain.bn.beta), rt::writes(y.range)},
      ApplyPush{x.batch, x.channels, x.length, kInEps.hi, kInEps.lo, kBnEps.hi, kBnEps.lo},
      Recorder::fold_groups(x.count(), wg), "norm_relu");
}

void record_norm_relu_backward(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                               const NormStats& stats, const FeatureMap& dy, const FeatureMap& dx,
                               Store store, const FeatureMap* residual) {
  OANET_CHECK(!residual || residual->count() == dx.count(), "norm_relu_backward: a residual of ",
              residual ? residual->count() : 0, " values for a gradient of ", dx.count());
  OANET_CHECK(x.packed() && dy.packed() && dx.packed() && (!residual || residual->packed()),
              "norm_relu_backward: a training step's maps are packed (rows as long as L)");
  const std::uint32_t wg = rec.tuning().reduce_wg;
  const std::uint32_t has_in = chain.instance_norm() ? 1 : 0;
  const bool texels = rec.texels_for({x.range, dy.range});
  const bool input_texels =
      residual ? rec.texels_for({x.range, dy.range, residual->range}) : texels;
  const bool input_quads = x.rows_in_quads() && dy.rows_in_quads() && dx.rows_in_quads() &&
                           (!residual || residual->rows_in_quads());
  rec.graph().dispatch(
      {rt::shader_module(net::norm_relu_backward_params, texels_if(texels)),
       {wg, 1, 1},
       {has_in, x.rows_in_quads() && dy.rows_in_quads() ? 1u : 0u}},
      {rt::reads(x.range), in_mean_binding(rec, chain, stats), in_var_binding(rec, chain, stats),
       rt::reads(stats.bn_mean), rt::reads(stats.bn_var), rt::reads(chain.bn.gamma),
       rt::reads(chain.bn.beta), rt::reads(dy.range), rt::writes(chain.bn.d_gamma),
       rt::writes(chain.bn.d_beta)},
      chain_push(x), {x.channels, 1, 1}, "norm_relu_backward_params");
  // The input's gradient needs Σ dy and Σ dy·x̂ over the global batch: their mean over the ranks,
  // each rank's in the units of its own shard's loss (docs/parallel.md).
  if (rec.synced())
    record_mean_over_ranks(rec, {chain.bn.d_gamma, chain.bn.d_beta},
                           "BatchNorm dγ, dβ of " + std::to_string(x.channels) + " channels");
  rec.graph().dispatch(
      {rt::shader_module(net::norm_relu_backward_input, texels_if(input_texels)),
       {wg, 1, 1},
       {has_in, store == Store::kAdd ? 1u : 0u, input_quads ? 1u : 0u, residual ? 1u : 0u}},
      {rt::reads(x.range), in_mean_binding(rec, chain, stats), in_var_binding(rec, chain, stats),
       rt::reads(stats.bn_mean), rt::reads(stats.bn_var), rt::reads(chain.bn.gamma),
       rt::reads(chain.bn.beta), rt::reads(dy.range), rt::reads(chain.bn.d_gamma),
       rt::reads(chain.bn.d_beta),
       store == Store::kAdd ? rt::read_writes(dx.range) : rt::writes(dx.range),
       residual ? rt::reads(residual->range) : rec.unused()},
      chain_push(x), {x.batch * x.channels, 1, 1}, "norm_relu_backward_input");
}

}  // namespace oanet::layers
