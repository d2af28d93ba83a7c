#include "layers/norm_ops.h"

#include "host/core/error.h"
#include "layers/float_pair.h"

namespace oanet::layers {

namespace {

using rt::ShaderId;

struct StatsPush {
  std::uint32_t batch, channels, length;
  float pre_eps, pre_eps_lo, momentum;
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

void record_statistics(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                       NormStats& stats, bool training) {
  const std::uint32_t wg = rec.tuning().reduce_wg;
  if (chain.instance_norm()) {
    rec.graph().dispatch({ShaderId::channel_stats_forward, {wg, 1, 1}, {1, 0, 0}},
                         {rt::reads(x.range), rec.unused(), rec.unused(), rt::writes(stats.in_mean),
                          rt::writes(stats.in_var), rec.unused(), rec.unused()},
                         StatsPush{x.batch, x.channels, x.length, kInEps.hi, kInEps.lo, 0.0f},
                         {x.batch * x.channels, 1, 1}, "instance_norm_stats");
  }
  if (!training) return;
  const std::uint32_t pre = chain.instance_norm() ? 1 : 0;
  rec.graph().dispatch(
      {ShaderId::channel_stats_forward, {wg, 1, 1}, {0, pre, 1}},
      {rt::reads(x.range), pre ? rt::reads(stats.in_mean) : rec.unused(),
       pre ? rt::reads(stats.in_var) : rec.unused(), rt::writes(stats.bn_mean),
       rt::writes(stats.bn_var), rt::read_writes(chain.bn.running_mean),
       rt::read_writes(chain.bn.running_var)},
      StatsPush{x.batch, x.channels, x.length, kInEps.hi, kInEps.lo, kBatchNormMomentum},
      {x.channels, 1, 1}, "batch_norm_stats");
}

rt::Binding in_mean_binding(const Recorder& rec, const NormChain& chain, const NormStats& s) {
  return chain.instance_norm() ? rt::reads(s.in_mean) : rec.unused();
}
rt::Binding in_var_binding(const Recorder& rec, const NormChain& chain, const NormStats& s) {
  return chain.instance_norm() ? rt::reads(s.in_var) : rec.unused();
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
  if (rec.fast()) {
    record_norm_affine(rec, chain, x, stats, training);
  } else {
    record_statistics(rec, chain, x, stats, training);
  }
  record_norm_relu_apply(rec, chain, x, stats, training, y);
}

void record_norm_affine(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                        NormStats& stats, bool training) {
  struct Push {
    std::uint32_t batch, channels, length;
    float in_eps, bn_eps, momentum;
  };
  OANET_CHECK(stats.affine.size_bytes() >= 2 * x.batch * std::uint64_t(x.channels) * sizeof(float),
              "norm_affine: statistics allocated for a smaller batch than ", x.batch);
  const std::uint32_t wg = rec.tuning().reduce_wg;
  const bool in = chain.instance_norm();
  rec.graph().dispatch(
      {ShaderId::norm_affine_forward, {wg, 1, 1}, {in ? 1u : 0u, training ? 1u : 0u}},
      {rt::reads(x.range), in ? rt::read_writes(stats.in_mean) : rec.unused(),
       in ? rt::read_writes(stats.in_var) : rec.unused(),
       training ? rt::writes(stats.bn_mean) : rec.unused(),
       training ? rt::writes(stats.bn_var) : rec.unused(),
       training ? rt::read_writes(chain.bn.running_mean) : rt::reads(chain.bn.running_mean),
       training ? rt::read_writes(chain.bn.running_var) : rt::reads(chain.bn.running_var),
       rt::reads(chain.bn.gamma), rt::reads(chain.bn.beta), rt::writes(stats.affine)},
      Push{x.batch, x.channels, x.length, float(kInstanceNormEpsilon), float(kBatchNormEpsilon),
           kBatchNormMomentum},
      {x.channels, 1, 1}, "norm_affine");
}

void record_norm_relu_apply(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                            const NormStats& stats, bool training, const FeatureMap& y) {
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  if (rec.fast()) {
    struct Push {
      std::uint32_t rows, length;
    };
    rec.graph().dispatch({ShaderId::norm_relu_affine_forward, {wg, 1, 1}},
                         {rt::reads(x.range), rt::reads(stats.affine), rt::writes(y.range)},
                         Push{x.batch * x.channels, x.length},
                         Recorder::fold_groups(x.count(), wg), "norm_relu_affine");
    return;
  }
  rec.graph().dispatch(
      {ShaderId::norm_relu_forward,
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
                               Store store) {
  const std::uint32_t wg = rec.tuning().reduce_wg;
  const std::uint32_t has_in = chain.instance_norm() ? 1 : 0;
  rec.graph().dispatch(
      {ShaderId::norm_relu_backward_params, {wg, 1, 1}, {has_in}},
      {rt::reads(x.range), in_mean_binding(rec, chain, stats), in_var_binding(rec, chain, stats),
       rt::reads(stats.bn_mean), rt::reads(stats.bn_var), rt::reads(chain.bn.gamma),
       rt::reads(chain.bn.beta), rt::reads(dy.range), rt::writes(chain.bn.d_gamma),
       rt::writes(chain.bn.d_beta)},
      chain_push(x), {x.channels, 1, 1}, "norm_relu_backward_params");
  rec.graph().dispatch(
      {ShaderId::norm_relu_backward_input, {wg, 1, 1}, {has_in, store == Store::kAdd ? 1u : 0u}},
      {rt::reads(x.range), in_mean_binding(rec, chain, stats), in_var_binding(rec, chain, stats),
       rt::reads(stats.bn_mean), rt::reads(stats.bn_var), rt::reads(chain.bn.gamma),
       rt::reads(chain.bn.beta), rt::reads(dy.range), rt::reads(chain.bn.d_gamma),
       rt::reads(chain.bn.d_beta),
       store == Store::kAdd ? rt::read_writes(dx.range) : rt::writes(dx.range)},
      chain_push(x), {x.batch * x.channels, 1, 1}, "norm_relu_backward_input");
}

}  // namespace oanet::layers
