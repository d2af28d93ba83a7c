#include "host/reference/diff_pool.h"

#include "host/reference/pointwise.h"

namespace oanet::reference {

DiffPool DiffPool::find(const ModelTables& tables, const std::string& name) {
  return DiffPool{NormActConv::find(tables, name + ".conv.1", name + ".conv.3", true)};
}

template <class T>
void diff_pool_forward(T* out, const T* in, const DiffPool& layer, const Arenas<T>& arenas,
                       std::int64_t batch, std::int64_t points, bool training,
                       DiffPoolSaved<T>& saved) {
  const FeatureShape x{batch, layer.channels(), points};  // in
  const FeatureShape s{batch, layer.clusters(), points};  // S
  const FeatureShape y{batch, layer.channels(), layer.clusters()};
  saved.assignment.resize(s.size());
  norm_act_conv_forward(saved.assignment.data(), in, layer.embed, arenas, batch, points, training,
                        saved.embed);
  for (std::int64_t b = 0; b < batch; ++b) {
    MapRM<T> a = sample_matrix(saved.assignment.data(), s, b);  // K×N
    // Row-wise softmax, shifted by the row maximum for range.
    const VectorX<T> row_max = a.rowwise().maxCoeff();
    a.colwise() -= row_max;
    a = a.array().exp().matrix();
    const VectorX<T> row_sum = a.rowwise().sum();
    a.array().colwise() /= row_sum.array();
    sample_matrix(out, y, b).noalias() = sample_matrix(in, x, b) * a.transpose();
  }
}

template <class T>
void diff_pool_backward(T* d_in, const T* d_out, const T* in, const DiffPool& layer,
                        const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                        const DiffPoolSaved<T>& saved) {
  const FeatureShape x{batch, layer.channels(), points};
  const FeatureShape s{batch, layer.clusters(), points};
  const FeatureShape y{batch, layer.channels(), layer.clusters()};
  std::vector<T> d_embed(s.size());  // B×K×N
  std::vector<T> d_direct(x.size());  // B×C×N, through the product's X factor
  for (std::int64_t b = 0; b < batch; ++b) {
    ConstMapRM<T> a = sample_matrix(saved.assignment.data(), s, b);  // K×N
    ConstMapRM<T> d_y = sample_matrix(d_out, y, b);                  // C×K
    sample_matrix(d_direct.data(), x, b).noalias() = d_y * a;
    MapRM<T> d_a = sample_matrix(d_embed.data(), s, b);               // K×N
    d_a.noalias() = d_y.transpose() * sample_matrix(in, x, b);
    // Softmax backward per row: d_embed = S ⊙ (dS − Σ_n dS ⊙ S).
    const VectorX<T> row_dot = (d_a.array() * a.array()).rowwise().sum();
    d_a = (a.array() * (d_a.colwise() - row_dot).array()).matrix();
  }
  norm_act_conv_backward(d_in, d_embed.data(), layer.embed, arenas, batch, points, saved.embed);
  add_inplace(d_in, d_direct.data(), x.size());
}

#define OANET_INSTANTIATE(T)                                                                 \
  template void diff_pool_forward<T>(T*, const T*, const DiffPool&, const Arenas<T>&,        \
                                     std::int64_t, std::int64_t, bool, DiffPoolSaved<T>&);   \
  template void diff_pool_backward<T>(T*, const T*, const T*, const DiffPool&,               \
                                      const Arenas<T>&, std::int64_t, std::int64_t,          \
                                      const DiffPoolSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::reference
