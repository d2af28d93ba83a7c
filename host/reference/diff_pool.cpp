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
    // Softmax and pooling product in double, each rounded once to T. In float these N-term
    // sums (exp normalizer, Σ_n x·S) and the unpool's dominate stage 0's logits error: doing
    // both in double cut it from 1.0e-5 to 1.4e-6 (eval) on the default fixture, and stage 1
    // amplifies stage 0's e_hat error ~1e3× through episym near the epipole.
    MatrixRM<double> s_d = a.template cast<double>();  // K×N
    // Row-wise softmax, shifted by the row maximum for range.
    const VectorX<double> row_max = s_d.rowwise().maxCoeff();
    s_d.colwise() -= row_max;
    s_d = s_d.array().exp().matrix();
    const VectorX<double> row_sum = s_d.rowwise().sum();
    s_d.array().colwise() /= row_sum.array();
    a = s_d.template cast<T>();
    const MatrixRM<double> pooled =
        sample_matrix(in, x, b).template cast<double>() * s_d.transpose();  // C×K
    sample_matrix(out, y, b) = pooled.template cast<T>();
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
