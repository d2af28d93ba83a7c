#include "layers/eight_point_ops.h"

#include "host/geometry/episym.h"
#include "layers/float_pair.h"

namespace oanet::layers {

namespace {
namespace net = shaders::net;
struct BatchPointsPush {
  std::uint32_t batch, points;
};
}  // namespace

void record_weights(const Recorder& rec, rt::BufferRange logits, std::uint64_t count,
                    rt::BufferRange weights) {
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  rec.graph().dispatch({rt::shader_module(net::weights_forward), {wg, 1, 1}, {}},
                       {rt::reads(logits), rt::writes(weights)},
                       static_cast<std::uint32_t>(count), {rt::groups_for(count, wg), 1, 1},
                       "weights");
}

void record_gram(const Recorder& rec, rt::BufferRange xs, rt::BufferRange weights,
                 std::uint32_t batch, std::uint32_t points, std::uint32_t pitch,
                 rt::BufferRange gram) {
  struct Push {
    std::uint32_t points, pitch;
  };
  const std::uint32_t wg = rec.tuning().gram_wg;
  rec.graph().dispatch({rt::shader_module(net::gram_forward), {wg, 1, 1}, {}},
                       {rt::reads(xs), rt::reads(weights), rt::writes(gram)}, Push{points, pitch},
                       {batch, 1, 1}, "gram");
}

void record_gram_backward(const Recorder& rec, rt::BufferRange xs, rt::BufferRange logits,
                          rt::BufferRange d_gram, std::uint32_t batch, std::uint32_t points,
                          rt::BufferRange dz) {
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  rec.graph().dispatch({rt::shader_module(net::gram_backward_logits), {wg, 1, 1}, {}},
                       {rt::reads(xs), rt::reads(logits), rt::reads(d_gram), rt::writes(dz)},
                       BatchPointsPush{batch, points},
                       {rt::groups_for(std::uint64_t(batch) * points, wg), 1, 1},
                       "gram_backward");
}

void record_episym(const Recorder& rec, rt::BufferRange xs, rt::BufferRange e, std::uint32_t batch,
                   std::uint32_t points, std::uint32_t pitch, rt::BufferRange residual) {
  struct Push {
    std::uint32_t batch, points;
    float eps, eps_lo;  // ε as a float pair
    std::uint32_t pitch;
  };
  const FloatPair eps = float_pair(kEpisymEpsilon);
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  rec.graph().dispatch({rt::shader_module(net::episym_forward), {wg, 1, 1}, {}},
                       {rt::reads(xs), rt::reads(e), rt::writes(residual)},
                       Push{batch, points, eps.hi, eps.lo, pitch},
                       {rt::groups_for(std::uint64_t(batch) * points, wg), 1, 1}, "episym");
}

void record_classification_loss(const Recorder& rec, rt::BufferRange logits, rt::BufferRange ys,
                                std::uint32_t batch, std::uint32_t points, float geod_th,
                                rt::BufferRange stats) {
  struct Push {
    std::uint32_t points;
    float geod_th;
  };
  const std::uint32_t wg = rec.tuning().reduce_wg;
  rec.graph().dispatch({rt::shader_module(net::classification_loss_forward), {wg, 1, 1}, {}},
                       {rt::reads(logits), rt::reads(ys), rt::writes(stats)},
                       Push{points, geod_th}, {batch, 1, 1}, "classification_loss");
}

void record_classification_loss_backward(const Recorder& rec, rt::BufferRange logits,
                                         rt::BufferRange ys, rt::BufferRange stats,
                                         std::uint32_t batch, std::uint32_t points,
                                         float geod_th, float weight, rt::BufferRange dz) {
  struct Push {
    std::uint32_t batch, points;
    float geod_th, weight;
  };
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  rec.graph().dispatch(
      {rt::shader_module(net::classification_loss_backward_logits), {wg, 1, 1}, {}},
      {rt::reads(logits), rt::reads(ys), rt::reads(stats), rt::read_writes(dz)},
      Push{batch, points, geod_th, weight},
      {rt::groups_for(std::uint64_t(batch) * points, wg), 1, 1}, "classification_loss_backward");
}

}  // namespace oanet::layers
