#include "host/cpu/oan_block.h"

#include "host/cpu/conv1x1.h"
#include "host/cpu/scratch.h"
#include "host/reference/pointwise.h"

namespace oanet::cpu {
namespace {

using reference::Arenas;
using reference::ConvShape;
using reference::PointCN;

// Runs |layers| in sequence from |in|, each output into |outs|[i].
template <class T>
void pointcn_chain_forward(const T* in, const std::vector<PointCN>& layers, const Arenas<T>& arenas,
                           std::int64_t batch, std::int64_t points, bool training,
                           std::vector<std::vector<T>>& outs, std::vector<PointCNSaved<T>>& saved) {
  outs.resize(layers.size());
  saved.resize(layers.size());
  for (std::size_t i = 0; i < layers.size(); ++i) {
    outs[i].resize(batch * layers[i].c_out() * points);
    pointcn_forward(outs[i].data(), i == 0 ? in : outs[i - 1].data(), layers[i], arenas, batch,
                    points, training, saved[i]);
  }
}

// Backward of pointcn_chain_forward: |d_x| holds d(last output) on entry, d(|in|) on exit.
template <class T>
void pointcn_chain_backward(Scratch<T>& d_x, const T* in, const std::vector<PointCN>& layers,
                            const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                            const std::vector<std::vector<T>>& outs,
                            const std::vector<PointCNSaved<T>>& saved) {
  for (std::size_t i = layers.size(); i-- > 0;) {
    Scratch<T> d_prev(batch * layers[i].c_in() * points);  // B×C_in×N
    pointcn_backward(d_prev.data(), d_x.data(), i == 0 ? in : outs[i - 1].data(), layers[i], arenas,
                     batch, points, saved[i]);
    d_x.swap(d_prev);
  }
}

}  // namespace

template <class T>
void oan_block_forward(const T* in, const reference::OanBlock& block, const Arenas<T>& arenas,
                       std::int64_t batch, std::int64_t points, bool training,
                       OanBlockSaved<T>& saved) {
  const std::int64_t c = block.channels(), k = block.clusters();
  saved.conv1.resize(batch * c * points);
  cpu::conv1x1_forward(saved.conv1.data(), in, arenas.parameters + block.conv1.weight,
                       arenas.parameters + block.conv1.bias,
                       ConvShape{batch, block.conv1.c_in, c, points});
  pointcn_chain_forward(saved.conv1.data(), block.l1_1, arenas, batch, points, training, saved.l1_1,
                        saved.l1_1_saved);
  const T* x1_1 = saved.l1_1.back().data();

  saved.down1.resize(batch * c * k);
  diff_pool_forward(saved.down1.data(), x1_1, block.down1, arenas, batch, points, training,
                    saved.down1_saved);
  saved.l2.resize(block.l2.size());
  saved.l2_saved.resize(block.l2.size());
  for (std::size_t i = 0; i < block.l2.size(); ++i) {
    saved.l2[i].resize(batch * c * k);
    oafilter_forward(saved.l2[i].data(), i == 0 ? saved.down1.data() : saved.l2[i - 1].data(),
                     block.l2[i], arenas, batch, training, saved.l2_saved[i]);
  }

  Scratch<T> up1(batch * c * points);  // B×C×N
  diff_unpool_forward(up1.data(), x1_1, saved.l2.back().data(), block.up1, arenas, batch, points,
                      training, saved.up1_saved);
  saved.concat.resize(batch * 2 * c * points);
  reference::concat_channels(saved.concat.data(), x1_1, c, up1.data(), c, batch, points);
  pointcn_chain_forward(saved.concat.data(), block.l1_2, arenas, batch, points, training,
                        saved.l1_2, saved.l1_2_saved);

  saved.logits.resize(batch * points);
  // The logits conv (C → 1, 1/C of a conv's work) as the reference computes it, in double: the
  // eight-point step weighs every point by it, and on the default parity fixture the float one
  // took eval e_hat from 2.75e-5 to 3.39e-5 (rule 2.36e-5).
  reference::conv1x1_forward(saved.logits.data(), saved.l1_2.back().data(),
                       arenas.parameters + block.output.weight,
                       arenas.parameters + block.output.bias, ConvShape{batch, c, 1, points});
}

template <class T>
void oan_block_backward(T* d_in, const T* d_logits, const T* in, const reference::OanBlock& block,
                        const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                        const OanBlockSaved<T>& saved) {
  const std::int64_t c = block.channels(), k = block.clusters();
  const std::int64_t point_size = batch * c * points, cluster_size = batch * c * k;
  const T* x1_1 = saved.l1_1.back().data();

  Scratch<T> d_x(point_size);  // B×C×N
  cpu::conv1x1_backward(d_x.data(), arenas.gradients + block.output.weight,
                        arenas.gradients + block.output.bias, d_logits, saved.l1_2.back().data(),
                        arenas.parameters + block.output.weight, ConvShape{batch, c, 1, points});
  pointcn_chain_backward(d_x, saved.concat.data(), block.l1_2, arenas, batch, points, saved.l1_2,
                         saved.l1_2_saved);

  Scratch<T> d_x1_1(point_size), d_up(point_size);  // B×C×N each
  reference::split_channels(d_x1_1.data(), c, d_up.data(), c, d_x.data(), batch, points);
  Scratch<T> d_up_in(point_size), d_cluster(cluster_size);  // B×C×N, B×C×K
  diff_unpool_backward(d_up_in.data(), d_cluster.data(), d_up.data(), x1_1, saved.l2.back().data(),
                       block.up1, arenas, batch, points, saved.up1_saved);
  reference::add_inplace(d_x1_1.data(), d_up_in.data(), point_size);

  Scratch<T> d_prev(cluster_size);  // B×C×K
  for (std::size_t i = block.l2.size(); i-- > 0;) {
    oafilter_backward(d_prev.data(), d_cluster.data(),
                      i == 0 ? saved.down1.data() : saved.l2[i - 1].data(), block.l2[i], arenas,
                      batch, saved.l2_saved[i]);
    d_cluster.swap(d_prev);
  }
  diff_pool_backward(d_up_in.data(), d_cluster.data(), x1_1, block.down1, arenas, batch, points,
                     saved.down1_saved);
  reference::add_inplace(d_x1_1.data(), d_up_in.data(), point_size);

  pointcn_chain_backward(d_x1_1, saved.conv1.data(), block.l1_1, arenas, batch, points, saved.l1_1,
                         saved.l1_1_saved);
  cpu::conv1x1_backward(d_in, arenas.gradients + block.conv1.weight,
                        arenas.gradients + block.conv1.bias, d_x1_1.data(), in,
                        arenas.parameters + block.conv1.weight,
                        ConvShape{batch, block.conv1.c_in, c, points});
}

#define OANET_INSTANTIATE(T)                                                                 \
  template void oan_block_forward<T>(const T*, const reference::OanBlock&, const Arenas<T>&, \
                                     std::int64_t, std::int64_t, bool, OanBlockSaved<T>&);   \
  template void oan_block_backward<T>(T*, const T*, const T*, const reference::OanBlock&,    \
                                      const Arenas<T>&, std::int64_t, std::int64_t,          \
                                      const OanBlockSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::cpu
