#include "host/reference/oan_block.h"

#include "host/reference/conv1x1.h"
#include "host/reference/pointwise.h"

namespace oanet::reference {

OanBlock OanBlock::find(const ModelTables& tables, const ModelConfig& config, int stage) {
  const std::string p = config.stage_prefix(stage) + ".";
  OanBlock block;
  block.conv1 = ConvSlots::find(tables, p + "conv1");
  for (int i = 0; i < config.blocks_per_part(); ++i) {
    const std::string index = std::to_string(i);
    block.l1_1.push_back(PointCN::find(tables, p + "l1_1." + index));
    block.l2.push_back(OAFilter::find(tables, p + "l2." + index));
    block.l1_2.push_back(PointCN::find(tables, p + "l1_2." + index));
  }
  block.down1 = DiffPool::find(tables, p + "down1");
  block.up1 = DiffUnpool::find(tables, p + "up1");
  block.output = ConvSlots::find(tables, p + "output");
  return block;
}

namespace {

// Runs |layers| in sequence from |in|, each output into |outs|[i].
template <class T>
void pointcn_chain_forward(const T* in, const std::vector<PointCN>& layers,
                           const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                           bool training, std::vector<std::vector<T>>& outs,
                           std::vector<PointCNSaved<T>>& saved) {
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
void pointcn_chain_backward(std::vector<T>& d_x, const T* in, const std::vector<PointCN>& layers,
                            const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                            const std::vector<std::vector<T>>& outs,
                            const std::vector<PointCNSaved<T>>& saved) {
  for (std::size_t i = layers.size(); i-- > 0;) {
    std::vector<T> d_prev(batch * layers[i].c_in() * points);  // B×C_in×N
    pointcn_backward(d_prev.data(), d_x.data(), i == 0 ? in : outs[i - 1].data(), layers[i],
                     arenas, batch, points, saved[i]);
    d_x.swap(d_prev);
  }
}

}  // namespace

template <class T>
void oan_block_forward(const T* in, const OanBlock& block, const Arenas<T>& arenas,
                       std::int64_t batch, std::int64_t points, bool training,
                       OanBlockSaved<T>& saved) {
  const std::int64_t c = block.channels(), k = block.clusters();
  saved.conv1.resize(batch * c * points);
  conv1x1_forward(saved.conv1.data(), in, arenas.parameters + block.conv1.weight,
                  arenas.parameters + block.conv1.bias,
                  ConvShape{batch, block.conv1.c_in, c, points});
  pointcn_chain_forward(saved.conv1.data(), block.l1_1, arenas, batch, points, training,
                        saved.l1_1, saved.l1_1_saved);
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

  saved.up1.resize(batch * c * points);
  diff_unpool_forward(saved.up1.data(), x1_1, saved.l2.back().data(), block.up1, arenas, batch,
                      points, training, saved.up1_saved);
  saved.concat.resize(batch * 2 * c * points);
  concat_channels(saved.concat.data(), x1_1, c, saved.up1.data(), c, batch, points);
  pointcn_chain_forward(saved.concat.data(), block.l1_2, arenas, batch, points, training,
                        saved.l1_2, saved.l1_2_saved);

  saved.logits.resize(batch * points);
  conv1x1_forward(saved.logits.data(), saved.l1_2.back().data(),
                  arenas.parameters + block.output.weight, arenas.parameters + block.output.bias,
                  ConvShape{batch, c, 1, points});
}

template <class T>
void oan_block_backward(T* d_in, const T* d_logits, const T* in, const OanBlock& block,
                        const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                        const OanBlockSaved<T>& saved) {
  const std::int64_t c = block.channels(), k = block.clusters();
  const std::int64_t point_size = batch * c * points, cluster_size = batch * c * k;
  const T* x1_1 = saved.l1_1.back().data();

  std::vector<T> d_x(point_size);  // B×C×N
  conv1x1_backward(d_x.data(), arenas.gradients + block.output.weight,
                   arenas.gradients + block.output.bias, d_logits, saved.l1_2.back().data(),
                   arenas.parameters + block.output.weight, ConvShape{batch, c, 1, points});
  pointcn_chain_backward(d_x, saved.concat.data(), block.l1_2, arenas, batch, points, saved.l1_2,
                         saved.l1_2_saved);

  std::vector<T> d_x1_1(point_size), d_up(point_size);  // B×C×N each
  split_channels(d_x1_1.data(), c, d_up.data(), c, d_x.data(), batch, points);
  std::vector<T> d_up_in(point_size), d_cluster(cluster_size);  // B×C×N, B×C×K
  diff_unpool_backward(d_up_in.data(), d_cluster.data(), d_up.data(), saved.l2.back().data(),
                       block.up1, arenas, batch, points, saved.up1_saved);
  add_inplace(d_x1_1.data(), d_up_in.data(), point_size);

  std::vector<T> d_prev(cluster_size);  // B×C×K
  for (std::size_t i = block.l2.size(); i-- > 0;) {
    oafilter_backward(d_prev.data(), d_cluster.data(), block.l2[i], arenas, batch,
                      saved.l2_saved[i]);
    d_cluster.swap(d_prev);
  }
  diff_pool_backward(d_up_in.data(), d_cluster.data(), x1_1, block.down1, arenas, batch, points,
                     saved.down1_saved);
  add_inplace(d_x1_1.data(), d_up_in.data(), point_size);

  pointcn_chain_backward(d_x1_1, saved.conv1.data(), block.l1_1, arenas, batch, points,
                         saved.l1_1, saved.l1_1_saved);
  conv1x1_backward(d_in, arenas.gradients + block.conv1.weight,
                   arenas.gradients + block.conv1.bias, d_x1_1.data(), in,
                   arenas.parameters + block.conv1.weight,
                   ConvShape{batch, block.conv1.c_in, c, points});
}

#define OANET_INSTANTIATE(T)                                                                  \
  template void oan_block_forward<T>(const T*, const OanBlock&, const Arenas<T>&,             \
                                     std::int64_t, std::int64_t, bool, OanBlockSaved<T>&);    \
  template void oan_block_backward<T>(T*, const T*, const T*, const OanBlock&,                \
                                      const Arenas<T>&, std::int64_t, std::int64_t,           \
                                      const OanBlockSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::reference
