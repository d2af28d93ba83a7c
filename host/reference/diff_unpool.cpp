#include "host/reference/diff_unpool.h"

namespace oanet::reference {

DiffUnpool DiffUnpool::find(const ModelTables& tables, const std::string& name) {
  return DiffUnpool{NormActConv::find(tables, name + ".conv.1", name + ".conv.3", true)};
}

template <class T>
void diff_unpool_forward(T* out, const T* in_up, const T* in_down, const DiffUnpool& layer,
                         const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                         bool training, DiffUnpoolSaved<T>& saved) {
  const FeatureShape s{batch, layer.clusters(), points};                 // S
  const FeatureShape down{batch, layer.channels(), layer.clusters()};    // in_down
  const FeatureShape y{batch, layer.channels(), points};                 // out
  saved.assignment.resize(s.size());
  norm_act_conv_forward(saved.assignment.data(), in_up, layer.embed, arenas, batch, points,
                        training, saved.embed);
  for (std::int64_t b = 0; b < batch; ++b) {
    MapRM<T> a = sample_matrix(saved.assignment.data(), s, b);  // K×N
    // Softmax and unpooling product in double, each rounded once to T (why: diff_pool.cpp).
    MatrixRM<double> s_d = a.template cast<double>();  // K×N
    // Column-wise softmax (over the clusters), shifted by the column maximum for range.
    const Eigen::Matrix<double, 1, Eigen::Dynamic> col_max = s_d.colwise().maxCoeff();
    s_d.rowwise() -= col_max;
    s_d = s_d.array().exp().matrix();
    const Eigen::Matrix<double, 1, Eigen::Dynamic> col_sum = s_d.colwise().sum();
    s_d.array().rowwise() /= col_sum.array();
    a = s_d.template cast<T>();
    const MatrixRM<double> unpooled =
        sample_matrix(in_down, down, b).template cast<double>() * s_d;  // C×N
    sample_matrix(out, y, b) = unpooled.template cast<T>();
  }
}

template <class T>
void diff_unpool_backward(T* d_up, T* d_down, const T* d_out, const T* in_down,
                          const DiffUnpool& layer, const Arenas<T>& arenas, std::int64_t batch,
                          std::int64_t points, const DiffUnpoolSaved<T>& saved) {
  const FeatureShape s{batch, layer.clusters(), points};
  const FeatureShape down{batch, layer.channels(), layer.clusters()};
  const FeatureShape y{batch, layer.channels(), points};
  std::vector<T> d_embed(s.size());  // B×K×N
  for (std::int64_t b = 0; b < batch; ++b) {
    ConstMapRM<T> a = sample_matrix(saved.assignment.data(), s, b);  // K×N
    ConstMapRM<T> d_y = sample_matrix(d_out, y, b);                  // C×N
    sample_matrix(d_down, down, b).noalias() = d_y * a.transpose();
    MapRM<T> d_a = sample_matrix(d_embed.data(), s, b);               // K×N
    d_a.noalias() = sample_matrix(in_down, down, b).transpose() * d_y;
    // Softmax backward per column: d_embed = S ⊙ (dS − Σ_k dS ⊙ S).
    const Eigen::Matrix<T, 1, Eigen::Dynamic> col_dot = (d_a.array() * a.array()).colwise().sum();
    d_a = (a.array() * (d_a.rowwise() - col_dot).array()).matrix();
  }
  norm_act_conv_backward(d_up, d_embed.data(), layer.embed, arenas, batch, points, saved.embed);
}

#define OANET_INSTANTIATE(T)                                                                   \
  template void diff_unpool_forward<T>(T*, const T*, const T*, const DiffUnpool&,              \
                                       const Arenas<T>&, std::int64_t, std::int64_t, bool,     \
                                       DiffUnpoolSaved<T>&);                                   \
  template void diff_unpool_backward<T>(T*, T*, const T*, const T*, const DiffUnpool&,         \
                                        const Arenas<T>&, std::int64_t, std::int64_t,          \
                                        const DiffUnpoolSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::reference
